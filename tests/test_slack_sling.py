"""Slack-sling criterion (RP-H103 4.3-4.4 simplified method) against a hand calculation."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from wxops.operability.slack_sling import forces, load_object, slack_sling_table
from wxops.operability.slack_sling_io import object_from_mapping
from wxops.weather.errors import ConfigError

G, RHO = 9.81, 1025.0

DOC = {
    "name": "box",
    "mass_kg": 20000.0,
    "lowering_speed_mps": 0.5,
    "tz_s": [5, 6, 7, 8, 9, 10],
    "crane_tip": {
        "tz_s": [3, 8, 13],
        "motion_m": [0.1, 0.3, 0.4],
        "velocity_mps": [0.1, 0.2, 0.2],
        "acceleration_mps2": [0.2, 0.15, 0.1],
    },
    "stages": [
        {
            "name": "splash",
            "volume_m3": 4.0,
            "slam_area_m2": 6.0,
            "slam_coefficient": 5.0,
            "waterline_area_m2": 1.5,
            "items": [
                {
                    "name": "box",
                    "mass_kg": 20000.0,
                    "added_mass_kg": 30000.0,
                    "volume_m3": 4.0,
                    "drag_area_m2": 6.0,
                    "drag_coefficient": 2.5,
                    "depth_m": 3.0,
                }
            ],
        }
    ],
}


def hand(hs: float, tz: float) -> dict[str, float]:
    """The RP formulas written out for DOC at Tz = 8 s (crane tip table point)."""
    eta, vct, act = 0.3 * hs, 0.2 * hs, 0.15 * hs  # 4.3.3, characteristic per m Hs
    zeta = 0.9 * hs  # 4.3.4.3
    w = 2 * math.pi / tz
    att = math.exp(-4 * math.pi**2 * 3.0 / (tz**2 * G))  # 4.3.4.4, d = 3 m
    vw0, vw, aw = zeta * w, zeta * w * att, zeta * w**2 * att
    vs = 0.5 + math.sqrt(vct**2 + vw0**2)  # 4.3.5.2
    f_slam = 0.5 * RHO * 5.0 * 6.0 * vs**2  # 4.3.5.1
    f_rho = RHO * G * 1.5 * math.sqrt(zeta**2 + eta**2)  # 4.3.6.1-2
    f_m = math.sqrt(((20000 + 30000) * act) ** 2 + ((RHO * 4.0 + 30000) * aw) ** 2)  # 4.3.7.1
    vr = 0.5 + math.sqrt(vct**2 + vw**2)  # 4.3.8.3
    f_d = 0.5 * RHO * 2.5 * 6.0 * vr**2  # 4.3.8.1
    f_hyd = math.sqrt((f_d + f_slam) ** 2 + (f_m - f_rho) ** 2)  # 4.3.9.2
    f_static = 20000 * G - RHO * 4.0 * G  # 4.2.2.2
    return {
        "f_slam": f_slam,
        "f_rho": f_rho,
        "f_m": f_m,
        "f_d": f_d,
        "f_hyd": f_hyd,
        "f_static_min": f_static,
    }


def test_forces_match_hand_calculation():
    obj = object_from_mapping(DOC)
    for hs in (0.5, 1.2, 2.0):
        got = forces(obj, obj.stages[0], hs, 8.0)
        for k, v in hand(hs, 8.0).items():
            assert float(got[k]) == pytest.approx(v, rel=1e-12), k


def test_limit_satisfies_criterion_exactly_at_tz8():
    res = slack_sling_table(object_from_mapping(DOC))
    row = res.details[res.details["tz"] == 8.0].iloc[0]
    h = row["hs_max"]
    assert not row["capped"]
    f = hand(h, 8.0)
    assert f["f_hyd"] == pytest.approx(0.9 * f["f_static_min"], rel=1e-6)
    assert hand(h - 0.01, 8.0)["f_hyd"] < 0.9 * f["f_static_min"] < hand(h + 0.01, 8.0)["f_hyd"]
    assert res.table.hs_max(np.array([8.0]))[0] == pytest.approx(h)
    assert res.table.period_variable == "tz"


def test_steepness_cap_of_4321():
    doc = {
        **DOC,
        "mass_kg": 2.0e6,
        "stages": [
            {**DOC["stages"][0], "items": [{**DOC["stages"][0]["items"][0], "mass_kg": 2.0e6}]}
        ],
    }
    res = slack_sling_table(object_from_mapping(doc))
    # a heavy object never goes slack: Hs is limited by Tz >= 8.9 sqrt(Hs/g) only
    np.testing.assert_allclose(res.table.hs_max_m, G * (res.table.periods_s / 8.9) ** 2)
    assert res.details["capped"].all()


def test_duration_factor_and_significant_basis():
    base = object_from_mapping(DOC)
    long = object_from_mapping({**DOC, "duration_min": 45})
    sig = object_from_mapping({**DOC, "crane_tip": {**DOC["crane_tip"], "basis": "significant"}})
    fb, fl, fs = (forces(o, o.stages[0], 1.0, 8.0) for o in (base, long, sig))
    assert float(fl["zeta_a"]) == pytest.approx(1.1 * float(fb["zeta_a"]))  # 4.3.4.2: Hs x 1.10
    assert float(fl["a_ct"]) == pytest.approx(float(fb["a_ct"]))  # crane tip unchanged
    assert float(fs["a_ct"]) == pytest.approx(1.8 * float(fb["a_ct"]))  # 4.3.3.11
    assert (
        slack_sling_table(long).table.hs_max(np.array([8.0]))[0]
        < slack_sling_table(base).table.hs_max(np.array([8.0]))[0]
    )


def test_period_independent_kinematics():
    obj = object_from_mapping({**DOC, "kinematics": "period-independent"})
    hs = 2.0
    f = forces(obj, obj.stages[0], hs, 8.0)
    vw0 = 0.30 * math.pi * math.sqrt(G * hs)  # 4.3.4.5 at d = 0
    vs = 0.5 + math.sqrt((0.2 * hs) ** 2 + vw0**2)
    assert float(f["f_slam"]) == pytest.approx(0.5 * RHO * 5 * 6 * vs**2, rel=1e-12)
    aw = 0.10 * math.pi * G * math.exp(-0.35 * 3.0 / hs)
    fm = math.sqrt((50000 * 0.15 * hs) ** 2 + ((RHO * 4 + 30000) * aw) ** 2)
    assert float(f["f_m"]) == pytest.approx(fm, rel=1e-12)
    res = slack_sling_table(obj)
    assert np.all(res.table.hs_max_m <= G * (res.table.periods_s / 10.6) ** 2 + 1e-9)  # 4.3.2.3


def test_example_object(repo_root):
    res = slack_sling_table(
        load_object(repo_root / "data" / "examples" / "object_suction_anchor.toml")
    )
    assert np.all(res.table.hs_max_m > 0) and np.all(np.diff(res.table.hs_max_m) > 0)
    assert set(res.details["stage"]) == {"top plate at surface", "submerged"}


def test_missing_fields_listed_at_once(tmp_path):
    p = tmp_path / "obj.toml"
    p.write_text(
        'name = "x"\nlowering_speed = 0.5\n[crane_tip]\ntz_s = [3, 13]\nmotion_m = [0.1, 0.2]\n'
        "[[stages]]\nvolume_m3 = 1.0\nslam_area_m2 = 2.0\n[[stages.items]]\nmass_kg = 1.0\n"
    )
    tomllib.loads(p.read_text())
    with pytest.raises(ConfigError) as e:
        load_object(p)
    msg = str(e.value)
    assert str(p) in msg
    for path in (
        "mass_kg: missing",
        "lowering_speed_mps: missing",
        "lowering_speed: unknown field",
        "crane_tip.velocity_mps: missing",
        "crane_tip.acceleration_mps2: missing",
        "stages[0].slam_coefficient: missing",
        "stages[0].items[0].added_mass_kg: missing",
        "stages[0].items[0].drag_coefficient: missing",
        "stages[0].items[0].depth_m: missing",
    ):
        assert path in msg, path


def test_floating_object_and_short_crane_table():
    stage = {k: v for k, v in DOC["stages"][0].items() if k != "items"}
    stage.update(added_mass_kg=30000.0, drag_area_m2=6.0, drag_coefficient=2.5, depth_m=3.0)
    with pytest.raises(ConfigError, match="floats"):
        slack_sling_table(object_from_mapping({**DOC, "mass_kg": 1000.0, "stages": [stage]}))
    with pytest.raises(ConfigError, match=r"stages\[0\]\.items: item masses sum to 20000 kg"):
        object_from_mapping({**DOC, "mass_kg": 30000.0})
    with pytest.raises(ConfigError, match="crane_tip.tz_s covers"):
        slack_sling_table(object_from_mapping(DOC), tz_s=np.array([2.0, 8.0]))


def test_object_common_form_dotted_and_inf(tmp_path):
    """Issue 11: one "N problems in object description FILE:" block, dotted paths, inf refused."""
    p = tmp_path / "obj.toml"
    p.write_text(
        'mass_kg = inf\nlowering_speed_mps = -0.5\nkinematics = "fast"\n'
        "[crane_tip]\ntz_s = [3, 5]\nmotion_m = [0.1, inf]\nvelocity_mps = [0.1, 0.2]\n"
        "acceleration_mps2 = [0.1, 0.2]\n[[stages]]\nvolume_m3 = 1.0\nslam_area_m2 = 2.0\n"
        "added_mass_kg = 1.0\ndrag_area_m2 = 1.0\ndrag_coefficient = 1.0\n"
    )
    with pytest.raises(ConfigError) as e:
        load_object(p)
    lines = str(e.value).splitlines()
    assert lines[0] == f"6 problems in object description {p}:"
    for part in (
        "  mass_kg: must be a finite number (got inf)",
        "  lowering_speed_mps: must be >= 0 (got -0.5)",
        "  crane_tip.motion_m[1]: must be a finite number (got inf)",
        "  stages[0].depth_m: missing (required when the stage has no items)",
        "  stages[0].slam_coefficient: missing (required when slam_area_m2 > 0)",
    ):
        assert part in lines, (part, lines)
    assert any(
        ln.startswith("  kinematics: Input should be 'period' or 'period-independent'")
        for ln in lines
    )
