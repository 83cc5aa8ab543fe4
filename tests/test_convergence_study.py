"""The convergence study's tables (shockbed.studies.convergence) on synthetic run rows."""

import math

import pandas as pd
import pytest
import yaml

from shockbed.studies import convergence as conv


def _runs(values, reading="T5_max_Pa", grids=(1.0, 2.0, 4.0, 8.0)):
    rows = []
    for m, delay in (("N2", 0.4e-3), ("N4", 0.1e-3)):
        for n, v in zip(grids, values):
            row = {"option_set": "elastic", "skeleton": "deformable", "c_s_m_s": 200.0,
                   "cells_per_mm": n, "material": m, "depth_mm": 138.0, "p1": 1e5,
                   "p5": 3.1e5, "compaction_delay_s": delay + 1e-6 / n, "wall_s": 1.0}
            for k in conv.READINGS:
                row[k] = v if k == reading else 1.0
            rows.append(row)
    return pd.DataFrame(rows)


def test_orders_of_a_first_order_sequence_and_the_production_verdict():
    # f(h) = f0 + C h: the differences halve, order 1 from either estimate
    values = [5e5 + 8e3 / n for n in (1.0, 2.0, 4.0, 8.0)]
    t = conv.convergence_table(_runs(values), production=2.0)
    r = t[(t["reading"] == "T5_max_Pa") & (t["material"] == "N2")].iloc[0]
    assert r["order_three_finest"] == pytest.approx(1.0)
    # against the finest, log2 |f_2 - f_8| / |f_4 - f_8| = log2 3 for first order (the
    # finest grid's own error biases it up; second order would give log2 5)
    assert r["order_against_finest"] == pytest.approx(math.log2(3.0))
    # |f_2 - f_8| = 3 kPa > 1 % of p5 - p1 = 2.1 kPa: not converged at 2 cells/mm
    assert r["error_production"] == pytest.approx(3e3) and r["converged"] == "no"
    t = conv.convergence_table(_runs([5e5 + 4e3 / n for n in (1.0, 2.0, 4.0, 8.0)]), 2.0)
    assert t[(t["reading"] == "T5_max_Pa")]["converged"].eq("yes").all()   # 1.5 kPa < 2.1


def test_c1_margin_is_n2s_delay_minus_the_bound_and_twice_n4s_in_samples_and_cells():
    t = conv.convergence_table(_runs([1.0] * 4), production=2.0)
    c1 = t[t["reading"] == "C1_margin_s"].iloc[0]
    # N2 0.4 ms + 1 us / n, N4 0.1 ms + 1 us / n: margin 0.1 ms - 1 us / n
    for n in (1.0, 2.0, 4.0, 8.0):
        m = 0.4e-3 + 1e-6 / n - 1e-4 - 2 * (0.1e-3 + 1e-6 / n)
        assert c1[f"at_{n:g}"] == pytest.approx(m)
        assert c1[f"samples_{n:g}"] == pytest.approx(m / 2e-6)
        assert c1[f"dx_over_c_s_{n:g}"] == pytest.approx(m * 200.0 / (1e-3 / n))
    assert c1["verdict_same_on_all_grids"] == "yes"
    assert set(conv.headline(t)["reading"]) >= {"C1_margin_s", "T5_max_Pa"}


def test_the_config_section_is_checked_and_names_its_jobs():
    cfg = yaml.safe_load(open("config/config.yaml"))
    conv.check(cfg)
    assert ("production", "N2", "138") in conv.cases(cfg)
    assert ("frictionless", "N4", "37") in conv.cases(cfg)
    bad = {**cfg, "convergence_study": {**cfg["convergence_study"],
                                        "production_cells_per_mm": 8.0}}
    with pytest.raises(ValueError, match="production_cells_per_mm"):
        conv.check(bad)
    spec = conv.spec_case(cfg, "production", "N2", "37")
    assert set(spec["deformable"]) == {"50", "200", "800", "1600"}
    assert spec["deformable"]["200"]["2"]["numerics"]["cells_per_mm"] == 2.0
    # the production set is the production deformable level (its side-wall friction), the
    # frictionless set the lossless elastic skeleton
    assert spec["deformable"]["200"]["2"]["model"]["wall_friction"] == 0.3
    free = conv.spec_case(cfg, "frictionless", "N2", "37")
    assert free["deformable"]["200"]["2"]["model"]["wall_friction"] == 0.0
    # both with the production level's grain flux (config model_studies.beyond.deformable)
    for s in (spec, free):
        assert s["deformable"]["200"]["2"]["numerics"]["grain_flux"] == "continuous"
    assert spec["rigid"]["2"]["numerics"]["grain_flux"] == "lax_friedrichs"   # unused, default
