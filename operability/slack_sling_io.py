"""Object description for the slack-sling analysis (TOML), validated with every problem listed at once.

Layout (units in the names; RP-H103 Section 4 symbols in brackets)::

    name = "suction anchor"
    mass_kg = 45000.0              # [M] mass in air = minimum mass (4.2.2.2), required
    lowering_speed_mps = 0.5       # [v_c] hook lowering speed (4.3.5.2: typically 0.50), required
    rho_kg_m3 = 1025.0             # optional, sea water density
    kinematics = "period"          # "period" (4.3.4.4) or "period-independent" (4.3.4.5)
    duration_min = 30              # optional; > 30 min multiplies Hs by 1.10 in the kinematics
    tz_s = [3, 4, 5, ..., 13]      # optional analysis grid (default whole seconds 3..13)
    extrapolate = false            # optional, copied to the resulting limit table

    [crane_tip]                    # per metre of Hs, by Tz (4.3.3), required
    basis = "characteristic"       # or "significant" (x 1.80, 4.3.3.11)
    tz_s = [3, 5, 7, 9, 11, 13]
    motion_m = [...]               # [eta_ct]  m per m Hs
    velocity_mps = [...]           # [v_ct]    m/s per m Hs
    acceleration_mps2 = [...]      # [a_ct]    m/s2 per m Hs

    [[stages]]                     # lowering stages, at least one
    name = "top plate at surface"
    volume_m3 = 12.0               # [V] displaced volume at this stage (static weight), required
    slam_area_m2 = 19.6            # [A_s] optional, 0 = no slamming
    slam_coefficient = 5.0         # [C_s] required when slam_area_m2 > 0
    waterline_area_m2 = 0.0        # [A_w] mean water line area in the surface zone, optional
      [[stages.items]]             # main items (4.3.9.5); without items the stage is one item
      name = "bucket"              #   with the object's mass and the stage's volume
      mass_kg = 45000.0            # [M_i]
      added_mass_kg = 80000.0      # [A33_i]
      volume_m3 = 12.0             # [V_i]
      drag_area_m2 = 19.6          # [A_pi]
      drag_coefficient = 2.5       # [C_D]
      depth_m = 2.0                # [d] still water to the item's centre of gravity
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wxops.weather.errors import ConfigError
from wxops.weather.tomlfile import read_toml

__all__ = ["Item", "Stage", "ObjectSpec", "load_object", "object_from_mapping"]

_ITEM_FIELDS = (
    "mass_kg",
    "added_mass_kg",
    "volume_m3",
    "drag_area_m2",
    "drag_coefficient",
    "depth_m",
)
_STAGE_ITEM_FIELDS = ("added_mass_kg", "drag_area_m2", "drag_coefficient", "depth_m")
_CRANE_FIELDS = ("tz_s", "motion_m", "velocity_mps", "acceleration_mps2")
_TOP = {
    "name",
    "mass_kg",
    "lowering_speed_mps",
    "rho_kg_m3",
    "kinematics",
    "duration_min",
    "tz_s",
    "extrapolate",
    "crane_tip",
    "stages",
    "description",
}
_STAGE = {
    "name",
    "volume_m3",
    "slam_area_m2",
    "slam_coefficient",
    "waterline_area_m2",
    "items",
    *_STAGE_ITEM_FIELDS,
}


@dataclass(frozen=True)
class Item:
    name: str
    mass_kg: float
    added_mass_kg: float
    volume_m3: float
    drag_area_m2: float
    drag_coefficient: float
    depth_m: float


@dataclass(frozen=True)
class Stage:
    name: str
    volume_m3: float
    items: tuple[Item, ...]
    slam_area_m2: float = 0.0
    slam_coefficient: float = 0.0
    waterline_area_m2: float = 0.0


@dataclass(frozen=True, eq=False)
class ObjectSpec:
    name: str
    mass_kg: float
    lowering_speed_mps: float
    crane_tz_s: np.ndarray
    crane_motion: np.ndarray
    crane_velocity: np.ndarray
    crane_acceleration: np.ndarray
    stages: tuple[Stage, ...]
    crane_basis: str = "characteristic"
    rho_kg_m3: float = 1025.0
    kinematics: str = "period"
    duration_min: float = 30.0
    tz_s: np.ndarray = field(default_factory=lambda: np.arange(3.0, 14.0))
    extrapolate: bool = False
    source: str = "object"


class _Checker:
    def __init__(self, where: str):
        self.where = where
        self.problems: list[str] = []

    def num(
        self,
        m: Mapping,
        key: str,
        path: str,
        *,
        required: bool = True,
        default: float = 0.0,
        positive: bool = False,
    ) -> float:
        if key not in m:
            if required:
                self.problems.append(f"{path}: missing")
            return default
        v = m[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            self.problems.append(f"{path}: expected a number, got {v!r}")
            return default
        if v < 0 or (positive and v == 0):
            self.problems.append(f"{path}: must be {'>' if positive else '>='} 0, got {v!r}")
        return float(v)

    def array(self, m: Mapping, key: str, path: str) -> np.ndarray:
        if key not in m:
            self.problems.append(f"{path}: missing")
            return np.array([])
        try:
            a = np.asarray(m[key], dtype=float)
        except (TypeError, ValueError):
            self.problems.append(f"{path}: expected a list of numbers")
            return np.array([])
        if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)) or np.any(a < 0):
            self.problems.append(f"{path}: expected a non-empty list of numbers >= 0")
        return a

    def unknown(self, m: Mapping, allowed: set[str], path: str) -> None:
        for k in sorted(set(m) - allowed):
            self.problems.append(f"{path + '.' if path else ''}{k}: unknown key")


def object_from_mapping(
    doc: Mapping[str, Any], *, where: str = "object", name: str | None = None
) -> ObjectSpec:
    """Validate a parsed object description; one ConfigError lists every problem (dotted paths)."""
    c = _Checker(where)
    c.unknown(doc, _TOP, "")
    mass = c.num(doc, "mass_kg", "mass_kg", positive=True)
    vc = c.num(doc, "lowering_speed_mps", "lowering_speed_mps")
    rho = c.num(doc, "rho_kg_m3", "rho_kg_m3", required=False, default=1025.0, positive=True)
    duration = c.num(
        doc, "duration_min", "duration_min", required=False, default=30.0, positive=True
    )
    kin = doc.get("kinematics", "period")
    if kin not in ("period", "period-independent"):
        c.problems.append(f"kinematics: 'period' or 'period-independent', got {kin!r}")
    ct = doc.get("crane_tip")
    arrays = {}
    basis = "characteristic"
    if not isinstance(ct, Mapping):
        for f in _CRANE_FIELDS:
            c.problems.append(f"crane_tip.{f}: missing")
    else:
        c.unknown(ct, {*_CRANE_FIELDS, "basis"}, "crane_tip")
        basis = ct.get("basis", "characteristic")
        if basis not in ("characteristic", "significant"):
            c.problems.append(f"crane_tip.basis: 'characteristic' or 'significant', got {basis!r}")
        for f in _CRANE_FIELDS:
            arrays[f] = c.array(ct, f, f"crane_tip.{f}")
        sizes = {a.size for a in arrays.values() if a.size}
        if len(sizes) > 1:
            c.problems.append(
                "crane_tip: tz_s, motion_m, velocity_mps and acceleration_mps2 need equal lengths"
            )
        t = arrays["tz_s"]
        if t.size > 1 and np.any(np.diff(t) <= 0):
            c.problems.append("crane_tip.tz_s: must be strictly increasing")
    stages_raw = doc.get("stages")
    stages: list[Stage] = []
    if not isinstance(stages_raw, list) or not stages_raw:
        c.problems.append("stages: missing (at least one [[stages]] table)")
        stages_raw = []
    for i, st in enumerate(stages_raw):
        p = f"stages[{i}]"
        if not isinstance(st, Mapping):
            c.problems.append(f"{p}: expected a table")
            continue
        c.unknown(st, _STAGE, p)
        vol = c.num(st, "volume_m3", f"{p}.volume_m3")
        slam_a = c.num(st, "slam_area_m2", f"{p}.slam_area_m2", required=False)
        slam_c = c.num(st, "slam_coefficient", f"{p}.slam_coefficient", required=slam_a > 0)
        aw = c.num(st, "waterline_area_m2", f"{p}.waterline_area_m2", required=False)
        items: list[Item] = []
        raw_items = st.get("items")
        if raw_items is None:
            vals = {f: c.num(st, f, f"{p}.{f}") for f in _STAGE_ITEM_FIELDS}
            items.append(
                Item(name=str(st.get("name", f"stage {i}")), mass_kg=mass, volume_m3=vol, **vals)
            )
        elif not isinstance(raw_items, list) or not raw_items:
            c.problems.append(f"{p}.items: expected at least one [[stages.items]] table")
        else:
            for j, it in enumerate(raw_items):
                q = f"{p}.items[{j}]"
                if not isinstance(it, Mapping):
                    c.problems.append(f"{q}: expected a table")
                    continue
                c.unknown(it, {*_ITEM_FIELDS, "name"}, q)
                vals = {f: c.num(it, f, f"{q}.{f}") for f in _ITEM_FIELDS}
                items.append(Item(name=str(it.get("name", f"item {j}")), **vals))
            total = sum(it.mass_kg for it in items)
            if mass > 0 and items and abs(total - mass) > 0.01 * mass:
                c.problems.append(
                    f"{p}.items: item masses sum to {total:g} kg but mass_kg is {mass:g} kg "
                    "(the items make up the object)"
                )
        stages.append(
            Stage(
                name=str(st.get("name", f"stage {i}")),
                volume_m3=vol,
                items=tuple(items),
                slam_area_m2=slam_a,
                slam_coefficient=slam_c,
                waterline_area_m2=aw,
            )
        )
    tz = (
        np.asarray(doc.get("tz_s", np.arange(3.0, 14.0)), dtype=float)
        if "tz_s" in doc
        else np.arange(3.0, 14.0)
    )
    extrapolate = doc.get("extrapolate", False)
    if not isinstance(extrapolate, bool):
        c.problems.append(f"extrapolate: expected true/false, got {extrapolate!r}")
    if c.problems:
        raise ConfigError(f"{where}: invalid object description: " + "; ".join(c.problems))
    return ObjectSpec(
        name=str(doc.get("name") or name or "object"),
        mass_kg=mass,
        lowering_speed_mps=vc,
        crane_tz_s=arrays["tz_s"],
        crane_motion=arrays["motion_m"],
        crane_velocity=arrays["velocity_mps"],
        crane_acceleration=arrays["acceleration_mps2"],
        stages=tuple(stages),
        crane_basis=basis,
        rho_kg_m3=rho,
        kinematics=kin,
        duration_min=duration,
        tz_s=tz,
        extrapolate=bool(extrapolate),
        source=where,
    )


def load_object(path: str | Path) -> ObjectSpec:
    """Read and validate an object TOML file (ConfigError naming the file and every bad field)."""
    path = Path(path)
    return object_from_mapping(
        read_toml(path, "object description"), where=str(path), name=path.stem
    )
