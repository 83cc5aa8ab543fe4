"""Metrics of one simulated run: functions of a Dataset in the shockbed schema.

Every quantity the paper reads off its traces is defined here by a deterministic
algorithm that needs no experimental curve. One module per job:

- :mod:`.reflection` -- :func:`reflection_metrics`: the reflection coefficients C_R and
  C_E of section 4.1 at the probe G above the layer, and the smoothness and
  monotonicity of the quasi-steady pressure behind the reflected shock (claims G1, G2).
- :mod:`.section` -- :func:`linear_section`: origin, duration and slope of the
  near-linear filtration part of the end-wall signal T4 (section 4.3, figures 7-13);
  :func:`rate_on_reference_section`: one run's T4 rate over another run's section
  (claim C3).
- :mod:`.paired` -- :func:`against_reference`: a run against the rigid model's run of
  the same case (claims C3, C6, C7).
- :mod:`.in_layer` -- :func:`min_rise_time` (sharpness of T1-T3, claim S1),
  :func:`max_overpressure`, :func:`overpressure_ratio` and :func:`increment_ratio`
  (claims S2 and X1), :func:`screened_ratio` (X1's diagnostic: T4 with a share of the
  grain stress, never a claim).
- :mod:`.skeleton` -- :func:`skeleton_metrics`: the deformable level's end-wall stress
  T5, its first maximum, the compaction and transmitted arrivals, the late levels
  (claims C1-C5, figures 6 and 9-13 (a)).
- :mod:`.table` -- :func:`run_metrics` / :func:`metrics_table`: one flat row per run
  (results/metrics/*.csv).
- :mod:`.signals` -- the trace tools they share (probe samples, moving median and mean,
  noise, line fits, crossings).
- :mod:`.longest_line` -- the former reading of the linear section, kept as the
  alternative that docs/metrics.md compares with; not part of the pipeline.

Conventions (docs/metrics.md): absolute pressures in Pa, times in s, t = 0 when the
incident shock reaches the layer surface.
"""
from .in_layer import (increment_ratio, max_overpressure, min_rise_time, overpressure_ratio,
                       screened_ratio)
from .paired import against_reference
from .reflection import reflection_metrics
from .section import linear_section, rate_on_reference_section
from .signals import QUASI_STEADY_WINDOW
from .skeleton import skeleton_metrics
from .table import metrics_table, run_metrics

__all__ = [
    "QUASI_STEADY_WINDOW",
    "reflection_metrics",
    "linear_section",
    "min_rise_time",
    "max_overpressure",
    "overpressure_ratio",
    "increment_ratio",
    "screened_ratio",
    "skeleton_metrics",
    "rate_on_reference_section",
    "against_reference",
    "run_metrics",
    "metrics_table",
]
