"""Claims C1-C7 and X1 of the deformable-skeleton level (docs/claims.md).

Synthetic metric tables: every verdict flips when its number crosses the threshold fixed
before any run, and the reading each test uses is the one its row states. One test on
real (coarse) runs: the compaction front's arrival follows the skeleton stiffness.
"""

import math

import pandas as pd
import pytest

from shockbed import claims as C
from shockbed.metrics import run_metrics
from shockbed.scene import Scene
from shockbed.simulate import simulate

P1, P5 = 1.0e5, 3.108e5
DEPTHS = (22.0, 37.0, 84.0, 138.0)
MS = 1e-3


PAIR = ("N2", "N4")
FIVE = ("N1", "N2", "N3", "N4", "N5")


def deformable_rows(over=None, materials=FIVE):
    """A deformable table on which every compaction claim holds (L* = 84 mm for all)."""
    rows = []
    for mat in materials:
        for d in DEPTHS:
            slope = 1e8 * (1.3 if d == 22.0 else 1.1 if d == 37.0 else 1.0)
            rows.append(dict(
                material=mat, depth_mm=d, p1=P1, p5=P5, skeleton_wave_speed_m_s=200.0,
                T4_arrival_s=0.5 * MS, compaction_arrival_s=(0.8 if mat == "N2" else 0.55) * MS,
                compaction_delay_s=(0.3 if mat == "N2" else 0.05) * MS,
                T5_max_time_s=0.5 * MS, origin_s=1.0 * MS, slope_Pa_s=slope, linear_found=True,
                slope_on_reference_Pa_s=slope, reference_rate_Pa_s=1e8,
                reference_origin_s=1.0 * MS,
                T5_late_mean_Pa=P5, T4_late_mean_Pa=P5,
                T4_T3_ratio_max=2.2 if (mat, d) == ("N2", 138.0) else 1.1,
                T5_gap_at_max_Pa=1.5e5, T5_gap_settled_s=1.5 * MS, T5_gap_renewed_ratio=0.3,
                wall_eps_at_max=0.40, wall_eps_rise=0.002,
                T4_excess_on_reference_Pa=0.02 * (P5 - P1),
                T4_excess_window_Pa=0.03 * (P5 - P1),
                T4_effect_max_Pa=3000.0 if mat in ("N2", "N4", "N5") else 1000.0))
    df = pd.DataFrame(rows)
    for (mat, d, col), v in (over or {}).items():
        df.loc[(df["material"] == mat) & (df["depth_mm"] == d), col] = v
    return df


def pair_rows(over=None):
    """:func:`deformable_rows` of N2 and N4 only (the claims that read those two)."""
    return deformable_rows(over, PAIR)


def rigid_rows(over=None):
    df = pd.DataFrame([dict(material=m, depth_mm=d, eps=0.4, origin_s=1.0 * MS, slope_Pa_s=1e8,
                            linear_found=True, T4_T3_ratio_max=1.0)
                       for m in ("N1", "N2", "N3", "N4", "N5") for d in DEPTHS])
    for (mat, d, col), v in (over or {}).items():
        df.loc[(df["material"] == mat) & (df["depth_mm"] == d), col] = v
    return df


def rows_of(deformable, rigid=None):
    return {r["id"]: r for r in C.compaction_claims(deformable, rigid_rows() if rigid is None
                                                     else rigid)}


def outcome(deformable, cid, rigid=None):
    return rows_of(deformable, rigid)[cid]["outcome"]


def test_all_hold_on_a_consistent_table():
    got = rows_of(deformable_rows())
    assert list(got) == ["C1", "C2", "C3", "C4", "C5", "C6", "C7", "X1"]
    assert {k: r["outcome"] for k, r in got.items()} == {k: C.REPRODUCED for k in got}
    assert got["C3"]["l_star_mm"] == {m: 84.0 for m in FIVE}
    assert all(r["headline"] for r in got.values())


# ----------------------------------------------------------------------- C1
@pytest.mark.parametrize("n2, n4, expected", [
    (0.11, 0.05, C.REPRODUCED), (0.09, 0.0, C.NOT_REPRODUCED),      # N2 > 0.1 ms
    (0.30, 0.149, C.REPRODUCED), (0.30, 0.151, C.NOT_REPRODUCED),   # more than twice N4's
    (0.30, -0.151, C.NOT_REPRODUCED),                               # the size of N4's delay
])
def test_c1_thresholds(n2, n4, expected):
    df = deformable_rows({("N2", 138.0, "compaction_delay_s"): n2 * MS,
                            ("N4", 138.0, "compaction_delay_s"): n4 * MS})
    assert outcome(df, "C1") == expected


def test_c1_other_reading_is_reported_when_it_differs():
    """N4's front arriving first: the signed reading passes, the test's reading does not."""
    df = deformable_rows({("N4", 138.0, "compaction_delay_s"): -0.5 * MS})
    row = rows_of(df)["C1"]
    assert row["outcome"] == C.NOT_REPRODUCED
    assert "|N4's delay|" in row["test"]
    assert "signed reading" in row["notes"] and "reproduced (differs" in row["notes"]
    assert "before the transmitted wave in N4" in row["notes"]


def test_c1_needs_both_materials_at_138():
    df = deformable_rows()
    assert outcome(df[df["material"] == "N2"], "C1") == C.MISSING
    assert outcome(deformable_rows({("N4", 138.0, "compaction_delay_s"): math.nan}),
                   "C1") == C.MISSING


# ----------------------------------------------------------------------- C2
def test_c2_flips_when_the_t5_maximum_passes_the_origin():
    assert outcome(deformable_rows({("N4", 37.0, "T5_max_time_s"): 1.0 * MS}),
                   "C2") == C.REPRODUCED
    row = rows_of(deformable_rows({("N4", 37.0, "T5_max_time_s"): 1.01 * MS}))["C2"]
    assert row["outcome"] == C.NOT_REPRODUCED and "N4 L=37" in row["simulated"]


def test_c2_reports_the_largest_t5_reading():
    df = pair_rows()
    df["T5_global_max_time_s"] = 0.5 * MS
    df.loc[(df["material"] == "N2") & (df["depth_mm"] == 84.0), "T5_global_max_time_s"] = 2.0 * MS
    row = rows_of(df)["C2"]
    assert row["outcome"] == C.REPRODUCED
    assert "largest T5 over 0-3 ms instead of the first maximum: 7/8 hold, not reproduced " \
           "(differs)" in row["notes"]


def test_c2_counts_sections_within_the_test_time_and_reports_the_others():
    df = pair_rows({("N4", 138.0, "origin_s"): 5.4 * MS,
                      ("N2", 22.0, "linear_found"): False})
    row = rows_of(df)["C2"]
    assert row["outcome"] == C.REPRODUCED and row["simulated"].startswith("6/6")
    assert "N4 L=138 5.40 ms" in row["notes"] and "7/7 hold" in row["notes"]
    assert "no section: N2 L=22" in row["notes"]


# ----------------------------------------------------------------------- C3
@pytest.mark.parametrize("rel, expected", [(0.049, C.REPRODUCED), (0.051, C.NOT_REPRODUCED)])
def test_c3_deepest_depth_must_agree_within_5_percent(rel, expected):
    df = deformable_rows({("N4", 138.0, "slope_on_reference_Pa_s"): 1e8 * (1 + rel)})
    assert outcome(df, "C3") == expected
    # the own-section slope is a reading in the notes, not the test
    df = deformable_rows({("N4", 138.0, "slope_Pa_s"): 1e8 * (1 + rel)})
    row = rows_of(df)["C3"]
    assert row["outcome"] == C.REPRODUCED
    assert ("reading 'own sections within 3 ms, one-sided depths differ': "
            + expected + (" (the same verdict)" if expected == C.REPRODUCED else " (differs)")
            ) in row["notes"]


def test_c3_compares_only_depths_whose_rigid_section_starts_within_the_test_time():
    df = deformable_rows({("N2", d, "reference_origin_s"): 3.5 * MS for d in DEPTHS})
    row = rows_of(df)["C3"]
    assert "N2:" not in row["simulated"] and "N4: L* 84 mm" in row["simulated"]


def test_c3_needs_a_difference_at_the_shallowest_depth():
    df = deformable_rows({("N2", 22.0, "slope_on_reference_Pa_s"): 1.04e8,
                          ("N2", 37.0, "slope_on_reference_Pa_s"): 1e8})
    row = rows_of(df)["C3"]
    assert row["outcome"] == C.NOT_REPRODUCED
    assert "N2 none (agrees down to 22 mm" in row["headline"]
    # L* moves with the depths that agree
    df = deformable_rows({("N2", 37.0, "slope_on_reference_Pa_s"): 1.0e8})
    assert rows_of(df)["C3"]["l_star_mm"]["N2"] == 37.0


def test_c3_one_sided_section_counts_as_a_difference_and_the_other_reading_is_reported():
    df = deformable_rows({("N4", 138.0, "linear_found"): False})
    row = rows_of(df)["C3"]
    assert row["outcome"] == C.REPRODUCED      # the test's rate needs no deformable section
    assert ("reading 'own sections within 3 ms, one-sided depths differ': not reproduced"
            in row["notes"])
    assert ("reading 'own sections within 3 ms, one-sided depths skipped': reproduced "
            "(the same verdict)") in row["notes"]


def test_c3_window_sections_starting_after_the_test_time():
    # a deformable section that starts after 3 ms is not the test's: one-sided at 138 mm
    df = deformable_rows({("N2", 138.0, "origin_s"): 5.4 * MS,
                            ("N2", 138.0, "slope_Pa_s"): 1.9e8})
    row = rows_of(df)["C3"]
    assert row["outcome"] == C.REPRODUCED
    assert ("reading 'own sections within 3 ms, one-sided depths differ': not reproduced"
            in row["notes"])
    assert "reading 'own sections, every section of the record': not reproduced" in row["notes"]


# ----------------------------------------------------------------------- C4
@pytest.mark.parametrize("t5, expected", [(1.029, C.REPRODUCED), (1.031, C.NOT_REPRODUCED)])
def test_c4_three_percent(t5, expected):
    df = deformable_rows({("N2", 37.0, "T5_late_mean_Pa"): t5 * P5})
    row = rows_of(df)["C4"]
    assert row["outcome"] == expected
    assert "overpressure scale" in row["notes"]


def test_c4_t4_below_p5_fails_and_a_short_record_is_missing():
    assert outcome(deformable_rows({("N2", 37.0, "T4_late_mean_Pa"): 0.96 * P5,
                                      ("N2", 37.0, "T5_late_mean_Pa"): 0.96 * P5}),
                   "C4") == C.NOT_REPRODUCED
    assert outcome(deformable_rows({("N2", 37.0, "T5_late_mean_Pa"): math.nan}),
                   "C4") == C.MISSING


# ------------------------------------------------------- every reading, in the notes
def test_each_claim_reports_its_other_readings_and_whether_they_differ():
    df = pair_rows()
    df["T4_T3_increment_ratio"] = 2.5
    df["compaction_delay_20_s"] = df["compaction_delay_s"]
    df["compaction_delay_50_s"] = -df["compaction_delay_s"]      # N2's front arrives first
    df["T4_meets_reference_s"] = 0.4 * MS                         # before the T5 maximum
    rows = rows_of(df)
    assert "increments reading" in rows["X1"]["notes"] and "max 2.50" in rows["X1"]["notes"]
    assert "reproduced (the same verdict)" in rows["X1"]["notes"]
    notes = rows["C1"]["notes"]
    assert "at 20 % of p5 - p1: delay N2 +0.300 ms" in notes and "(the same verdict)" in notes
    assert "at 50 % of p5 - p1: delay N2 -0.300 ms, N4 -0.050 ms, not reproduced (differs)" in notes
    assert ("paper's origin (where the deformable T4 meets the rigid T4): 0/8 hold, not "
            "reproduced (differs)") in rows["C2"]["notes"]
    assert "reading 'rigid section, tolerance 10%': reproduced (the same verdict)" \
        in rows["C3"]["notes"]


def test_the_increments_reading_says_when_the_rigid_model_passes_it_too():
    df = pair_rows()
    df["T4_T3_increment_ratio"] = 2.5
    rigid = rigid_rows()
    rigid["T4_T3_increment_ratio"] = 1.2
    rigid.loc[(rigid["material"] == "N2") & (rigid["depth_mm"] == 22.0), "T4_T3_increment_ratio"] = 2.3
    notes = rows_of(df, rigid)["X1"]["notes"]
    assert ("the rigid model's max 2.30 (N2 L=22): this reading does not single out the "
            "compaction wave") in notes
    rigid["T4_T3_increment_ratio"] = 1.2
    assert "rigid model's max 1.20 (N2 L=22)" in rows_of(df, rigid)["X1"]["notes"]
    assert "single out" not in rows_of(df, rigid)["X1"]["notes"]


def test_c3_ten_percent_reading_can_differ():
    df = pair_rows({("N2", 138.0, "slope_on_reference_Pa_s"): 1.07e8})
    row = rows_of(df)["C3"]
    assert row["outcome"] == C.NOT_REPRODUCED
    assert "reading 'rigid section, tolerance 10%': reproduced (differs)" in row["notes"]


# ------------------------------------------------------------------- C5-C7
@pytest.mark.parametrize("col,value,expected", [
    ("T5_gap_renewed_ratio", 0.49, C.REPRODUCED), ("T5_gap_renewed_ratio", 0.51, C.NOT_REPRODUCED),
    ("T5_gap_settled_s", math.nan, C.NOT_REPRODUCED), ("wall_eps_rise", -1e-4, C.NOT_REPRODUCED)])
def test_c5_relaxation_renewed_pulse_and_porosity(col, value, expected):
    assert outcome(deformable_rows({("N4", 138.0, col): value}), "C5") == expected


def test_c5_without_the_wall_porosity_is_missing_not_a_verdict():
    row = rows_of(deformable_rows({("N2", 37.0, "wall_eps_rise"): math.nan}))["C5"]
    assert row["outcome"] == C.MISSING and "wall_porosity" in row["notes"]


@pytest.mark.parametrize("excess,expected", [(0.011, C.REPRODUCED), (0.009, C.NOT_REPRODUCED)])
def test_c6_one_percent_of_p5_minus_p1(excess, expected):
    df = deformable_rows({("N4", 138.0, "T4_excess_on_reference_Pa"): excess * (P5 - P1)})
    row = rows_of(df)["C6"]
    assert row["outcome"] == expected and "1-3 ms" in row["notes"]


@pytest.mark.parametrize("n3,expected", [(2999.0, C.REPRODUCED), (3001.0, C.NOT_REPRODUCED)])
def test_c7_each_small_tau_material_beats_each_large_one_at_both_depths(n3, expected):
    assert outcome(deformable_rows({("N3", 37.0, "T4_effect_max_Pa"): n3}), "C7") == expected


def test_c7_needs_all_five_materials():
    df = deformable_rows()
    assert outcome(df[df["material"] != "N5"], "C7") == C.MISSING


# ----------------------------------------------------------------------- X1
@pytest.mark.parametrize("ratio, expected", [(2.0, C.REPRODUCED), (1.99, C.NOT_REPRODUCED)])
def test_x1_threshold(ratio, expected):
    df = deformable_rows({("N2", 138.0, "T4_T3_ratio_max"): ratio})
    row = rows_of(df)["X1"]
    assert row["outcome"] == expected
    assert "rigid max ratio 1.00" in row["notes"]


def test_x1_notes_the_screened_diagnostic_without_changing_the_outcome():
    df = deformable_rows({("N2", 138.0, "T4_T3_ratio_max"): 1.5})
    plain = rows_of(df)["X1"]
    df["X1_screened_ratio_0.20"] = 1.2
    df.loc[(df["material"] == "N4") & (df["depth_mm"] == 138.0), "X1_screened_ratio_0.20"] = 2.5
    df.loc[df["material"] == "N1", "X1_screened_ratio_0.20"] = 9.0     # not an X1 material
    row = rows_of(df)["X1"]
    assert row["outcome"] == plain["outcome"] == C.NOT_REPRODUCED
    assert "diagnostic, not a claim" in row["notes"] and "kappa 0.20: 2.50 (N4 138 mm)" in row["notes"]
    assert "diagnostic" not in plain["notes"]


def test_x1_counts_n2_n4_with_t3_in_the_layer_only():
    df = deformable_rows({("N2", 138.0, "T4_T3_ratio_max"): 1.5})
    extra = pd.DataFrame([dict(df.iloc[0]) | dict(material="N1", depth_mm=138.0,
                                                 T4_T3_ratio_max=3.0),
                          dict(df.iloc[0]) | dict(material="N2", depth_mm=15.0,
                                                 T4_T3_ratio_max=3.0)])
    assert outcome(pd.concat([df, extra], ignore_index=True), "X1") == C.NOT_REPRODUCED


def test_without_deformable_rows():
    got = rows_of(pd.DataFrame(), rigid_rows())
    assert {k: r["outcome"] for k, r in got.items()} == {
        "C1": C.MISSING, "C2": C.MISSING, "C3": C.MISSING, "C4": C.MISSING,
        "C5": C.MISSING, "C6": C.MISSING, "C7": C.MISSING, "X1": C.NOT_TESTABLE}
    assert "rigid max ratio 1.00" in got["X1"]["notes"]


def test_one_stiffness_at_a_time():
    df = deformable_rows()
    df.loc[0, "skeleton_wave_speed_m_s"] = 400.0
    with pytest.raises(ValueError, match="one stiffness"):
        C.compaction_claims(df, rigid_rows())


def test_ledger_takes_the_deformable_rows_by_study():
    runs = pd.concat([rigid_rows().assign(study="production"),
                      deformable_rows().assign(study="deformable")], ignore_index=True)
    got = {r["id"]: r for r in C.evaluate_claims(runs)}
    ids = ("X1", "C1", "C2", "C3", "C4", "C5", "C6", "C7")
    assert [k for k in got if k in ids] == list(ids)
    assert all(got[k]["outcome"] == C.REPRODUCED for k in ids)
    # the deformable rows are not production runs: the rigid claims do not see them
    assert len(C.production_runs(runs)) == len(rigid_rows())


# ---------------------------------------------------------------- real runs
def test_compaction_front_follows_the_stiffness_on_real_runs():
    """N2, 138 mm, 1 cell/mm: a soft skeleton's front lags the transmitted wave by more
    than C1's 0.1 ms, a stiff one's arrives first (travel time 138 mm / c_s)."""
    delays = {}
    for c in (100.0, 1600.0):
        scene = Scene.from_dict({"layer": {"material": "N2", "depth_mm": 138.0},
                                 "numerics": {"cells_per_mm": 1.0},
                                 "output": {"sample_us": 10.0}})
        scene = scene.with_overrides({"model.skeleton": "deformable",
                                      "model.skeleton_wave_speed": c})
        delays[c] = run_metrics(simulate(scene))["compaction_delay_s"]
    assert delays[100.0] > C.C1_MIN_DELAY_S
    assert delays[1600.0] < 0.0
