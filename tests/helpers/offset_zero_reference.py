"""Reference traces of the rigid level at offset 0 (tests/data/offset_zero_reference.npz).

The file was written by running this module with the package of commit 02782c0 (the
rigid loop before the layer could leave the end-wall), twice: with an empty numba cache
(``fresh/``: the kernels compiled in the process) and again with that cache (``cached/``).
The two differ in the last bits (pre-existing: a kernel loaded from numba's cache does
not run exactly the instructions of the one compiled in the process; up to 5.5 Pa at G in
the column scene), so a run of today's code must equal one of the two, bit for bit::

    export NUMBA_CACHE_DIR=/tmp/empty PYTHONPATH=<old tree>/src
    python tests/helpers/offset_zero_reference.py fresh.npz     # compiles
    python tests/helpers/offset_zero_reference.py cached.npz    # loads the cache
"""

import sys

import numpy as np

SCENES = {
    "column_N2_L037": {"layer": {"material": "N2", "depth_mm": 37.0}, "output": {"t_end_ms": 1.5}},
    "tube_N4_L138": {"layer": {"material": "N4", "depth_mm": 138.0}, "output": {"t_end_ms": 1.0},
                     "geometry": {"tube": "shock_tube", "channel_mm": 400.0, "driver_mm": 300.0},
                     "numerics": {"cells_per_mm": 2.0}},
}
VARIABLES = ("pressure", "temperature", "velocity", "time")


def traces(key):
    """The arrays of reference scene ``key``, computed by the package on the path."""
    from shockbed.scene import Scene
    from shockbed.simulate import simulate
    ds = simulate(Scene.from_dict(SCENES[key]))
    return {v: ds[v].values for v in VARIABLES}


if __name__ == "__main__":
    np.savez_compressed(sys.argv[1], **{f"{key}/{v}": a for key in SCENES
                                        for v, a in traces(key).items()})
