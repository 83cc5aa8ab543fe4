"""The named inputs and outputs a workflow rule hands to a study's ``task``.

The study rules' job (:func:`shockbed.jobs.study`) passes
``dict(input.items())``: a name that holds one file may come as a path or as a
one-item list, a name that holds several as a list (or as a path when there is one).
Every ``task`` of :mod:`shockbed.studies` reads its files through these two functions.
"""

from __future__ import annotations


def file_list(value) -> list:
    """A named input or output as a list of paths (a single file comes as a string)."""
    return [value] if isinstance(value, str) else list(value)


def one_file(value):
    """The one path of a named input or output (a one-item list gives its item)."""
    return value[0] if isinstance(value, (list, tuple)) else value
