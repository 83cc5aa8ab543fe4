"""Figures of the paper (figures 2-13), computed from shockbed runs.

Every function returns a :class:`matplotlib.figure.Figure` (Agg canvas, no pyplot) that
plots OVERPRESSURE p - p1 in bar (``p1 = ds.attrs["p1"]``) against time in ms
(t = 0 when the incident shock reaches the layer surface). Computed results are lines
(or open points), numbers quoted in the paper's text are grey reference lines, bands or
legend notes labelled "paper (text)", and measured data appear only when digitised
frames are passed in (black markers, "measured (digitised)"): nothing is invented.
Each function takes ``note``, small grey text drawn under the axes (assumptions).

Figures 5-13 optionally draw the deformable-skeleton level (beyond the paper) beside the
rigid model, which stays "the paper's model": keyword ``deformable`` (figures 5, 7-13)
or ``field_deformable`` (figure 6). Every deformable curve is labelled "beyond the paper"
with the assumed stiffness its run file records (``skeleton_wave_speed_m_s``); without
those inputs a figure draws the paper's model alone.

Modules: :mod:`.style` (style, palette, legends, :func:`save_figure`), :mod:`._common`
(reading runs, metrics rows and digitised data), :mod:`.ahead` (figures 2-3, gas ahead of
the layer), :mod:`.inside` (figures 4-6, gas inside the layer), :mod:`.endwall` (figures
7-13, end-wall pressure); beside the paper's figures, :mod:`.model_studies` (the model
studies' figures and the uncertainty bands drawn onto figures 3, 5 and 9-13),
:mod:`.studies` (the numerical studies), :mod:`.compaction` (the compaction study) and
:mod:`.experiment` (one's own measured traces over the computed ones).
"""

from .ahead import fig02, fig03
from .endwall import (fig07, fig08, fig09, fig10, fig11, fig12, fig13,
                      linear_section_vs_depth, t4_vs_depth)
from .inside import compaction_front, fig04, fig05, fig06, first_arrival
from .style import (DOUBLE_COLUMN_IN, MATERIAL_COLORS, SINGLE_COLUMN_IN, material_color,
                    save_figure)

FIGURES = {2: fig02, 3: fig03, 4: fig04, 5: fig05, 6: fig06, 7: fig07, 8: fig08,
           9: fig09, 10: fig10, 11: fig11, 12: fig12, 13: fig13}

__all__ = ["fig02", "fig03", "fig04", "fig05", "fig06", "fig07", "fig08", "fig09",
           "fig10", "fig11", "fig12", "fig13", "linear_section_vs_depth", "t4_vs_depth",
           "first_arrival", "compaction_front", "save_figure", "material_color", "MATERIAL_COLORS",
           "SINGLE_COLUMN_IN", "DOUBLE_COLUMN_IN", "FIGURES"]
