"""Limiting Hs from the slack-sling criterion of the Simplified Method, RP-H103 Section 4.

For each Tz, the largest Hs with ``F_hyd <= 0.9 F_static_min`` (4.4.3.3) over
the Tz range of 4.3.2.1, per lowering stage; the table is the minimum over
stages. Formulas (rho = 1025 kg/m3 unless given, g = 9.81 m/s2):

* static weight, 4.2.1.1 / 4.2.2.2: ``F_static_min = M g - rho V g`` (V: the
  stage's displaced volume; M: mass in air, the minimum mass);
* wave kinematics, 4.3.4.3-4.3.4.4 (``kinematics = "period"``):
  ``zeta_a = 0.9 Hs``, ``v_w = zeta_a (2 pi/Tz) exp(-4 pi^2 d/(Tz^2 g))``,
  ``a_w = zeta_a (2 pi/Tz)^2 exp(-4 pi^2 d/(Tz^2 g))``, or 4.3.4.5
  (``"period-independent"``): ``v_w = 0.30 pi sqrt(g Hs) exp(-0.35 d/Hs)``,
  ``a_w = 0.10 pi g exp(-0.35 d/Hs)``; Hs in these is multiplied by 1.10 when
  the lowering takes longer than 30 min (4.3.4.2);
* crane tip: characteristic single amplitudes ``eta_ct, v_ct, a_ct`` per metre
  of Hs by Tz, given; ``basis = "significant"`` multiplies by 1.80 (4.3.3.11);
* slamming, 4.3.5: ``F_slam = 0.5 rho C_s A_s v_s^2``,
  ``v_s = v_c + sqrt(v_ct^2 + v_w(d=0)^2)``;
* varying buoyancy, 4.3.6: ``F_rho = rho g A_w sqrt(zeta_a^2 + eta_ct^2)``;
* mass force per item, 4.3.7.1:
  ``F_Mi = sqrt(((M_i + A33_i) a_ct)^2 + ((rho V_i + A33_i) a_w(d_i))^2)``;
* drag per item, 4.3.8: ``F_Di = 0.5 rho C_D A_pi v_r^2``,
  ``v_r = v_c + sqrt(v_ct^2 + v_w(d_i)^2)``;
* sums and combination, 4.3.9.6 / 4.3.9.2: ``F_M = sum F_Mi``, ``F_D = sum F_Di``,
  ``F_hyd = sqrt((F_D + F_slam)^2 + (F_M - F_rho)^2)``.

The Tz range of 4.3.2.1 (``Tz >= 8.9 sqrt(Hs/g)``; 4.3.2.3 ``10.6 sqrt(Hs/g)``
for period-independent kinematics) caps Hs at each Tz:
``Hs <= g (Tz/8.9)^2``; ``capped`` says where that cap, not the criterion,
governs. ``F_hyd`` need not grow monotonically with Hs when buoyancy
variation dominates, so the limit is the first Hs (scanned in 0.01 m, then
refined) at which the criterion fails: conservative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from wxops.operability.limits import LimitTable
from wxops.operability.slack_sling_io import ObjectSpec, Stage, load_object
from wxops.operability.spectra import G
from wxops.weather.errors import ConfigError

__all__ = [
    "ObjectSpec",
    "Stage",
    "load_object",
    "forces",
    "SlackSlingResult",
    "slack_sling_table",
    "tz_cap_factor",
]

_SIG_TO_CHAR = 1.80  # most probable largest / significant, 4.3.3.11
_MARGIN = 0.9


def tz_cap_factor(kinematics: str) -> float:
    """``c`` in ``Tz >= c sqrt(Hs/g)``: 8.9 (4.3.2.1) or 10.6 (4.3.2.3)."""
    return 8.9 if kinematics == "period" else 10.6


def forces(
    obj: ObjectSpec, stage: Stage, hs_m: np.ndarray | float, tz_s: float
) -> dict[str, np.ndarray]:
    """Characteristic force components [N] at ``hs_m`` and one ``tz_s`` (module docstring)."""
    hs = np.asarray(hs_m, dtype=float)
    rho = obj.rho_kg_m3
    hk = hs * (1.10 if obj.duration_min > 30.0 else 1.0)  # 4.3.4.2
    k = _SIG_TO_CHAR if obj.crane_basis == "significant" else 1.0
    eta_ct = k * np.interp(tz_s, obj.crane_tz_s, obj.crane_motion) * hs
    v_ct = k * np.interp(tz_s, obj.crane_tz_s, obj.crane_velocity) * hs
    a_ct = k * np.interp(tz_s, obj.crane_tz_s, obj.crane_acceleration) * hs
    zeta = 0.9 * hk

    def kin(d: float) -> tuple[np.ndarray, np.ndarray]:
        if obj.kinematics == "period":
            att = math.exp(-4.0 * math.pi**2 * d / (tz_s**2 * G))
            w = 2.0 * math.pi / tz_s
            return zeta * w * att, zeta * w**2 * att
        with np.errstate(divide="ignore", over="ignore"):  # per step here, one float above
            att_h = np.where(hk > 0, np.exp(-0.35 * d / np.where(hk > 0, hk, 1.0)), 0.0)
        return 0.30 * math.pi * np.sqrt(G * hk) * att_h, 0.10 * math.pi * G * att_h

    vw0, _ = kin(0.0)
    vs = obj.lowering_speed_mps + np.sqrt(v_ct**2 + vw0**2)
    f_slam = 0.5 * rho * stage.slam_coefficient * stage.slam_area_m2 * vs**2
    f_rho = rho * G * stage.waterline_area_m2 * np.sqrt(zeta**2 + eta_ct**2)
    f_m = np.zeros_like(hs)
    f_d = np.zeros_like(hs)
    for it in stage.items:
        vw, aw = kin(it.depth_m)
        f_m = f_m + np.sqrt(
            ((it.mass_kg + it.added_mass_kg) * a_ct) ** 2
            + ((rho * it.volume_m3 + it.added_mass_kg) * aw) ** 2
        )
        vr = obj.lowering_speed_mps + np.sqrt(v_ct**2 + vw**2)
        f_d = f_d + 0.5 * rho * it.drag_coefficient * it.drag_area_m2 * vr**2
    f_hyd = np.sqrt((f_d + f_slam) ** 2 + (f_m - f_rho) ** 2)
    f_static = obj.mass_kg * G - rho * stage.volume_m3 * G
    return {
        "f_slam": f_slam,
        "f_rho": f_rho,
        "f_m": f_m,
        "f_d": f_d,
        "f_hyd": f_hyd,
        "f_static_min": np.full_like(hs, f_static),
        "v_s": vs,
        "eta_ct": eta_ct,
        "v_ct": v_ct,
        "a_ct": a_ct,
        "zeta_a": zeta,
    }


@dataclass(frozen=True, eq=False)
class SlackSlingResult:
    """``table``: the limiting-Hs table (Tz); ``details``: per stage and Tz, the limit and forces."""

    table: LimitTable
    details: pd.DataFrame


def _limit_one(obj: ObjectSpec, stage: Stage, tz: float, step: float = 0.01) -> tuple[float, bool]:
    cap = G * (tz / tz_cap_factor(obj.kinematics)) ** 2
    grid = np.arange(0.0, cap + step, step)
    grid[-1] = min(grid[-1], cap)
    f = forces(obj, stage, grid, tz)
    ok = f["f_hyd"] <= _MARGIN * f["f_static_min"]
    if ok.all():
        return float(cap), True
    first = int(np.argmin(ok))
    if first == 0:
        return 0.0, False
    a, b = grid[first - 1], grid[first]

    def g(h: float) -> float:
        fh = forces(obj, stage, h, tz)
        return float(fh["f_hyd"] - _MARGIN * fh["f_static_min"])

    return float(brentq(g, a, b, xtol=1e-6)), False


def slack_sling_table(obj: ObjectSpec | str, *, tz_s: np.ndarray | None = None) -> SlackSlingResult:
    """Limiting-Hs table from the slack-sling criterion (module docstring), min over stages.

    ``tz_s`` default: the object's ``tz_s``, else whole seconds 3..13 s (4.3.2.1:
    steps of 1 s suffice; the upper end 13 s).
    """
    if not isinstance(obj, ObjectSpec):
        obj = load_object(obj)
    tz = np.asarray(tz_s if tz_s is not None else obj.tz_s, dtype=float)
    if tz.size == 0 or np.any(np.diff(tz) <= 0):
        raise ConfigError(f"{obj.source}: tz_s must be strictly increasing")
    lo, hi = obj.crane_tz_s[0], obj.crane_tz_s[-1]
    if tz[0] < lo - 1e-9 or tz[-1] > hi + 1e-9:
        raise ConfigError(
            f"{obj.source}: crane_tip.tz_s covers {lo:g}-{hi:g} s but the analysis needs "
            f"{tz[0]:g}-{tz[-1]:g} s"
        )
    rows = []
    for st in obj.stages:
        fs = obj.mass_kg * G - obj.rho_kg_m3 * st.volume_m3 * G
        if fs <= 0:
            raise ConfigError(
                f"{obj.source}: stage {st.name!r}: F_static_min = {fs:.4g} N <= 0 "
                "(the object floats); the slack-sling criterion cannot be met"
            )
        for t in tz:  # ~11 periods x a few stages
            hmax, capped = _limit_one(obj, st, float(t))
            f = forces(obj, st, hmax, float(t))
            rows.append(
                {
                    "stage": st.name,
                    "tz": float(t),
                    "hs_max": hmax,
                    "capped": capped,
                    **{k: float(v) for k, v in f.items() if k.startswith("f_")},
                }
            )
    details = pd.DataFrame(rows)
    per_tz = details.pivot(index="tz", columns="stage", values="hs_max")
    hs = per_tz.min(axis=1).to_numpy()
    details["governing"] = np.isclose(details["hs_max"].to_numpy(), np.tile(hs, len(obj.stages)))
    table = LimitTable(
        name=f"slack sling {obj.name}",
        period_variable="tz",
        periods_s=per_tz.index.to_numpy(dtype=float),
        hs_max_m=hs,
        extrapolate=obj.extrapolate,
    )
    return SlackSlingResult(table=table, details=details)
