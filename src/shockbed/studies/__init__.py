"""Numerical studies of shockbed itself (not figures of the paper).

Modules
-------
work_precision
    Error against wall time for every flux, limiter, time integration and
    source integrator, with observed orders and the Pareto front (issue 4).
stability
    Where the methods fail: Courant number, source stiffness, the porosity
    jump and the incident Mach number, each classified stable / oscillating /
    failed by a stated criterion (issue 4).

Each module keeps its numerical helpers (plain arrays) apart from the
orchestration (scenes, runs, files) and from the workflow glue (``spec_*``,
``targets``, ``task``) that ``workflow/rules/studies_numerics.smk`` calls.
"""
