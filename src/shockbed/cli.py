"""Command line: ``shockbed run``, ``shockbed materials``, ``shockbed bench``, ``shockbed compare``.

The modules that read or write netCDF (:mod:`shockbed.io` and what imports it) are
imported by the commands that use them: xarray takes most of a second to import, which
``shockbed materials`` and ``--help`` need not wait for.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .materials import table_rows
from .models import SimulationError
from .scene import Scene


def _parse_sets(items):
    overrides = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE, e.g. --set model.drag=none")
        overrides[key.strip()] = value
    return overrides


def build_scene(args) -> Scene:
    """Scene from the ``run`` options: named flags first, then every ``--set``."""
    overrides = {"layer.material": args.material, "layer.depth_mm": args.depth_mm}
    if args.materials is not None:
        overrides["layer.materials_file"] = args.materials
    if args.cells_per_mm is not None:
        overrides["numerics.cells_per_mm"] = args.cells_per_mm
    if args.t_end_ms is not None:
        overrides["output.t_end_ms"] = args.t_end_ms
    overrides.update(_parse_sets(args.set))
    return Scene().with_overrides(overrides)


def _run(args):
    from .io import write_dataset    # lazy: xarray (module docstring)
    from .simulate import simulate

    scene = build_scene(args)
    ds = simulate(scene, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    write_dataset(ds, args.out)
    a = ds.attrs
    print(f"{a['material']} L={a['depth_mm']:g} mm -> {args.out}: {a['cells']} cells, "
          f"{a['steps']} steps, wall {a['wall_time_s']:.3f} s, "
          f"{a['cell_updates_per_s'] / 1e6:.1f} M cell updates/s")
    if a["probes_not_covered"]:
        print(f"note: probes {a['probes_not_covered']} lie outside the layer (above it, or in "
              f"the gap below it) and were not recorded", file=sys.stderr)


def _materials(args):
    rows = table_rows()
    head = (f"{'id':4} {'material':9} {'d mm':>6} {'rho_p':>7} {'rho_c':>7} {'eps':>5} {'eps*':>6} "
            f"{'f mm2':>8} {'f* mm2':>8} {'tau_p* s':>8} {'c_s J/kgK':>9}")
    print(head)
    for r in rows:
        print(f"{r['id']:4} {r['material']:9} {r['d_mm']:6.2f} {r['rho_p_kg_m3']:7.0f} "
              f"{r['rho_c_kg_m3']:7.0f} {r['eps_printed']:5.2f} {r['eps_recomputed']:6.3f} "
              f"{r['f_printed_mm2']:8.5f} {r['f_recomputed_mm2']:8.5f} {r['tau_p_s']:8.2f} "
              f"{r['solid_cp_J_kgK']:9.0f}")
    print("* recomputed: eps = 1 - rho_c/rho_p, f by Carman-Kozeny [1] with the printed eps, "
          "tau_p = rho_p d^2/(18 mu), mu = 1.71e-5 Pa s; c_s is an assumption (not in the paper)")


def _bench(args):
    from .bench import main as bench_main    # lazy: xarray (module docstring)

    bench_main(cases=args.case, repeat=args.repeat)


def _warm(args):
    from .warmup import warm, warm_in_children    # lazy: xarray (module docstring)

    if args.children:
        if args.level:
            raise ValueError("shockbed warm: --children warms every level; give no --level")
        try:
            warm_in_children()
        except RuntimeError as exc:     # each child printed its own error above
            sys.exit(f"shockbed: error: {exc}")
        return
    for level, seconds in warm(args.level or None).items():
        print(f"{level}: {seconds:.1f} s", flush=True)


def _compare(args):
    from .compare import compare_trees, report    # lazy: xarray (module docstring)

    for root in (args.old, args.new):
        if not Path(root).is_dir():
            raise ValueError(f"{root} is not a folder of results")
    text, same = report(compare_trees(args.old, args.new))
    print(text)
    if not same:
        sys.exit(1)


def main(argv=None):
    """Entry point of the ``shockbed`` console command."""
    parser = argparse.ArgumentParser(prog="shockbed", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="simulate one material and depth, write a netCDF file")
    run.add_argument("--material", required=True,
                     help="Table 1 code N1 .. N5, a code of --materials FILE, or custom "
                          "(then --set layer.d_mm=, layer.rho_p_g_cm3=, layer.eps= or "
                          "layer.rho_c_g_cm3=, layer.solid_cp=)")
    run.add_argument("--materials", metavar="FILE",
                     help="materials CSV in Table 1's format (data/table1.csv) to take --material from")
    run.add_argument("--depth-mm", required=True, type=float,
                     help="layer depth L in mm, up to geometry.test_section_mm (default 140)")
    run.add_argument("--out", required=True, help="output netCDF path")
    run.add_argument("--cells-per-mm", type=float, help="grid resolution (default 4)")
    run.add_argument("--t-end-ms", type=float, help="end time after the shock reaches the layer")
    run.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="any scene field, e.g. model.drag=none, numerics.limiter=mc (repeatable)")
    run.set_defaults(func=_run)

    mat = sub.add_parser("materials", help="Table 1 as printed beside the recomputed eps, f, tau_p")
    mat.set_defaults(func=_materials)

    bench = sub.add_parser("bench", help="throughput benchmark, one JSON line per case")
    bench.add_argument("--case", action="append", help="case name (default: all)")
    bench.add_argument("--repeat", type=int, default=3, help="runs per case; the fastest counts")
    bench.set_defaults(func=_bench)

    warm = sub.add_parser("warm", help="compile the kernels of each model level into the cache")
    warm.add_argument("--level", action="append", help="euler, filtration or deformable "
                                                        "(repeatable; default: all)")
    warm.add_argument("--children", action="store_true",
                      help="every level in child processes, the deformable loop beside the "
                           "others (what the workflow does before its jobs)")
    warm.set_defaults(func=_warm)

    cmp = sub.add_parser("compare", help="are two results folders bit-identical? a line a file")
    cmp.add_argument("old", help="reference results folder, e.g. a checkout's results/")
    cmp.add_argument("new", help="results folder to compare with it")
    cmp.set_defaults(func=_compare)

    args = parser.parse_args(argv)
    from .io import DatasetReadError    # lazy: xarray (module docstring), after --help

    try:
        args.func(args)
    except (ValueError, DatasetReadError, FileNotFoundError) as exc:
        parser.exit(2, f"shockbed: error: {exc}\n")
    except SimulationError as exc:
        parser.exit(3, f"shockbed: simulation stopped: {exc}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
