"""The named inputs and outputs a workflow rule hands to a study's ``task``.

The study rules' job (:func:`shockbed.jobs.study`) passes
``dict(input.items())``: a name that holds one file may come as a path or as a
one-item list, a name that holds several as a list (or as a path when there is one).
Every ``task`` of :mod:`shockbed.studies` reads its files through these two functions;
:func:`config_section` reads a study's section of the config.
"""

from __future__ import annotations


def file_list(value) -> list:
    """A named input or output as a list of paths (a single file comes as a string)."""
    return [value] if isinstance(value, str) else list(value)


def one_file(value):
    """The one path of a named input or output (a one-item list gives its item)."""
    return value[0] if isinstance(value, (list, tuple)) else value


def config_section(cfg: dict, name: str, keys) -> dict:
    """The study section ``name`` of a variant config, with every key of ``keys``.

    Raises
    ------
    KeyError
        Naming the missing section or key (``name.key is missing``).
    """
    if name not in cfg:
        raise KeyError(f"{name} is missing")
    section = cfg[name]
    for key in keys:
        if key not in section:
            raise KeyError(f"{name}.{key} is missing")
    return section
