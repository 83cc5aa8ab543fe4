"""Numbers that more than one module needs: the one place each is defined.

Units
-----
PA_PER_BAR
    Pascals in a bar (figures and tables print bar, the code computes in Pa).

The paper's scene
-----------------
TEST_TIME_S
    The shock tube's test time after the reflection at the layer (s): the paper's
    traces and its statements cover 0-3 ms, and the metrics' windows end there.
FIG03_DEPTH_MM, DEEP_DEPTH_MM
    The layer depths (mm) at which the paper states its figure 3 (L = 37 mm) and its
    deep-layer figures 4-5 (L = 138 mm) results.
FIG02_CASES
    The (material, depth in mm) cases of the paper's figure 2: the runs its rule needs
    and the panels the figure draws.
"""

PA_PER_BAR = 1.0e5
TEST_TIME_S = 3.0e-3
FIG03_DEPTH_MM = 37
DEEP_DEPTH_MM = 138
FIG02_CASES = (("N2", 22), ("N2", 84), ("N4", 22), ("N4", 84))
