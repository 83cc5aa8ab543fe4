"""Plain helpers shared by several test modules (fixtures live in ``conftest.py``).

Test modules import them as ``from helpers.grids import centres``: the ``pythonpath``
option in ``pyproject.toml`` puts ``tests/`` on the import path, so the same import works
under pytest's default import mode and under ``--import-mode=importlib``, where neither
``conftest`` nor another test module can be imported by name.
"""
