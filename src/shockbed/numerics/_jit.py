"""The one compilation setting shared by every kernel."""

from numba import njit

# Fast-math without the flags that assume no NaN/inf (the positivity check
# must still see them) and without reassociation (keeps the symmetric and
# at-rest cases exact).
FASTMATH = {"nsz", "arcp", "contract", "afn"}

kernel = njit(cache=True, fastmath=FASTMATH)
