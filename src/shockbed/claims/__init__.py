"""Claims ledger: each checkable statement of the paper faced with the simulations.

One small function per claim (ids T1 ... C4: :data:`CLAIMS`, also listed with their
tests in ``data/claims.csv``; where each statement and threshold comes from:
docs/claims.md), registered with the decorator :func:`claim`. Each takes the inputs its
registry line names -- the metrics table of :func:`shockbed.metrics.metrics_table`
(``table``), the Table 1 rows, the Datasets, the digitised points, the deformable level's
rows -- and returns one ledger row::

    {"id", "statement", "simulated", "test", "outcome", "notes"}

The outcome is one of :data:`OUTCOMES`. The thresholds are fixed before any result is
seen, and a claim that fails is reported as such: nothing is tuned to make it pass.

Modules
    :mod:`~shockbed.claims.ledger` (vocabulary, statements, registry, shared helpers,
    :func:`evaluate_claims`, :func:`write_ledger`), :mod:`~shockbed.claims.rigid` (the
    paper's model: T1-M2), :mod:`~shockbed.claims.compaction` (the deformable-skeleton
    level: X1, C1-C7, :func:`compaction_claims`), :mod:`~shockbed.claims.windows` (the
    full tube's test time: :func:`apply_test_windows`), :mod:`~shockbed.claims.digitised`
    (:func:`load_digitised`, :func:`score_digitised`).

Adding a claim
    Its statement in :data:`CLAIMS` (the position is the ledger's order) and in
    ``data/claims.csv``, and one function ``@claim("C5", needs=("deformable",))`` in the
    module of its level.

Which runs count
    Claims about the paper's experiments use the *production* runs. When the table has a
    ``study`` column, production rows are those with ``study`` empty or ``"production"``;
    ``study == "f_sweep"`` rows add the permeability sweep of claim R1 and ``study ==
    "porosity"`` rows are the +-10 % porosity runs of claim M1; ``study ==
    "deformable"`` rows are the deformable-skeleton level, read by claims C1-C7 and X1
    only (against the production rows). Without a ``study`` column, the nominal porosity
    of a material is its most frequent value over all its runs (ties: the one nearest the
    median); each (material, depth) group contributes the row nearest that value and the
    other rows of the group are read as porosity perturbations. Add a ``study`` column to
    avoid relying on this.

Digitised points
    :func:`load_digitised` reads the files documented in ``data/digitised/README.md``;
    :func:`score_digitised` compares them with a computed curve with the tolerance
    max(digitisation error, 5 % -- the paper's pressure uncertainty).
"""
from .compaction import (C1_MIN_DELAY_S, check_C1, check_C2, check_C3, check_C4, check_C5,
                         check_C6, check_C7, check_X1,
                         compaction_claims, compaction_ids)
from .digitised import DigitisedSet, load_digitised, score_digitised
from .ledger import (CLAIMS, INPUTS, MISSING, NEEDS_DIGITISED, NOT_REPRODUCED, NOT_TESTABLE,
                     OUTCOMES, REGISTRY, REPRODUCED, claim, evaluate_claims, production_runs,
                     write_ledger)
from .rigid import (check_E1, check_E2, check_G1, check_G2, check_M1, check_M2, check_R1,
                    check_R2, check_R3, check_S1, check_S2, check_S2a, check_S2t, check_T1,
                    check_T2)
from .windows import apply_test_windows

__all__ = [
    "OUTCOMES", "REPRODUCED", "NOT_REPRODUCED", "NOT_TESTABLE", "NEEDS_DIGITISED", "MISSING",
    "CLAIMS",
    "INPUTS",
    "REGISTRY",
    "claim",
    "DigitisedSet",
    "production_runs",
    "check_T1", "check_T2", "check_G1", "check_G2", "check_R1", "check_R2",
    "check_R3", "check_S1", "check_S2", "check_S2a", "check_S2t", "check_E1", "check_E2",
    "check_M1", "check_M2", "check_X1",
    "check_C1", "check_C2", "check_C3", "check_C4", "check_C5", "check_C6", "check_C7",
    "compaction_claims",
    "compaction_ids", "C1_MIN_DELAY_S",
    "evaluate_claims",
    "apply_test_windows",
    "write_ledger",
    "load_digitised",
    "score_digitised",
]
