"""Studies of shockbed itself and of its model (not figures of the paper).

Modules
-------
Numerical studies (rules in ``workflow/rules/studies_numerics.smk``):

work_precision
    Error against wall time for every flux, limiter, time integration and
    source integrator, with observed orders and the Pareto front.
work_precision_summary
    The work-precision table's vocabulary, its observed orders and Pareto
    front, and the markdown summary written from it.
stability
    Where the methods fail: Courant number, source stiffness, the porosity
    jump and the incident Mach number, each classified stable / oscillating /
    failed by a stated criterion.

Model studies (rules in ``workflow/rules/studies_model.smk`` and
``studies_compaction.smk``):

hierarchy
    How far each cheaper model (adiabatic, isothermal, Darcy, filtration) is
    from the full one on each figure's observables, and at what cost; chooses
    the model level of every figure.
shock_tube
    The full shock tube against the short scene: where the test time ends, and
    the window claims R2, R3 and S2 are read in.
uncertainty
    One-at-a-time sensitivity of the metrics to the inputs the paper does not
    pin down, and the bands drawn on figures 3, 5 and 9-13.
compaction
    Claims C1-C7 and X1 against the deformable skeleton's assumed stiffness.

rule_files
    How a rule's named inputs and outputs reach a study's ``task``.

Each study keeps its numerical helpers (plain arrays) apart from the
orchestration (scenes, runs, files) and from the workflow glue (``spec_*``,
``targets``, ``task``) that the rules call through :func:`shockbed.jobs.study`.
"""
