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
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field

from wxops.weather.tomlfile import read_toml
from wxops.weather.validation import (
    FiniteFloat,
    NonNegativeFloat,
    PositiveFloat,
    Problems,
    Schema,
    validate,
)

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


# every physical input here is finite and >= 0 (NonNegativeFloat refuses inf and NaN)


class _ItemSchema(Schema):
    name: str | None = None
    mass_kg: NonNegativeFloat
    added_mass_kg: NonNegativeFloat
    volume_m3: NonNegativeFloat
    drag_area_m2: NonNegativeFloat
    drag_coefficient: NonNegativeFloat
    depth_m: NonNegativeFloat


class _StageSchema(Schema):
    name: str | None = None
    volume_m3: NonNegativeFloat
    slam_area_m2: NonNegativeFloat = 0.0
    slam_coefficient: NonNegativeFloat | None = (
        None  # required when slam_area_m2 > 0 (checked below)
    )
    waterline_area_m2: NonNegativeFloat = 0.0
    items: Annotated[list[_ItemSchema], Field(min_length=1)] | None = None
    # a stage without items is one item: these four are then required (checked below)
    added_mass_kg: NonNegativeFloat | None = None
    drag_area_m2: NonNegativeFloat | None = None
    drag_coefficient: NonNegativeFloat | None = None
    depth_m: NonNegativeFloat | None = None


class _CraneTipSchema(Schema):
    basis: Literal["characteristic", "significant"] = "characteristic"
    tz_s: Annotated[list[NonNegativeFloat], Field(min_length=1)]
    motion_m: Annotated[list[NonNegativeFloat], Field(min_length=1)]
    velocity_mps: Annotated[list[NonNegativeFloat], Field(min_length=1)]
    acceleration_mps2: Annotated[list[NonNegativeFloat], Field(min_length=1)]


class ObjectSchema(Schema):
    """The object TOML file (module docstring); cross-field rules are in :func:`object_from_mapping`."""

    name: str | None = None
    description: str | None = None
    mass_kg: PositiveFloat
    lowering_speed_mps: NonNegativeFloat
    rho_kg_m3: PositiveFloat = 1025.0
    kinematics: Literal["period", "period-independent"] = "period"
    duration_min: PositiveFloat = 30.0
    tz_s: list[FiniteFloat] | None = None
    extrapolate: bool = False
    crane_tip: _CraneTipSchema
    stages: Annotated[list[_StageSchema], Field(min_length=1)]


def _raw_requirements(doc: Mapping[str, Any], probs: Problems) -> None:
    """Fields required by another field's value, checked on the raw mapping so that they are
    listed together with the schema's problems even when other parts of the file are wrong."""
    stages = doc.get("stages")
    if not isinstance(stages, list):
        return
    for i, st in enumerate(stages):
        if not isinstance(st, Mapping):
            continue
        area = st.get("slam_area_m2", 0.0)
        if (
            isinstance(area, (int, float))
            and not isinstance(area, bool)
            and area > 0
            and "slam_coefficient" not in st
        ):
            probs.add(f"stages[{i}].slam_coefficient", "missing (required when slam_area_m2 > 0)")
        if "items" not in st:
            for f in _STAGE_ITEM_FIELDS:
                if f not in st:
                    probs.add(f"stages[{i}].{f}", "missing (required when the stage has no items)")


def _model_requirements(spec: ObjectSchema, probs: Problems) -> None:
    """Rules across validated fields (lengths, order, item masses)."""
    ct = spec.crane_tip
    if len({len(ct.tz_s), len(ct.motion_m), len(ct.velocity_mps), len(ct.acceleration_mps2)}) > 1:
        probs.add(
            "crane_tip", "tz_s, motion_m, velocity_mps and acceleration_mps2 need equal lengths"
        )
    if len(ct.tz_s) > 1 and np.any(np.diff(ct.tz_s) <= 0):
        probs.add("crane_tip.tz_s", "must be strictly increasing")
    for i, st in enumerate(spec.stages):
        if st.items is not None:
            total = sum(it.mass_kg for it in st.items)
            if abs(total - spec.mass_kg) > 0.01 * spec.mass_kg:
                probs.add(
                    f"stages[{i}].items",
                    f"item masses sum to {total:g} kg but mass_kg is "
                    f"{spec.mass_kg:g} kg (the items make up the object)",
                )


def object_from_mapping(
    doc: Mapping[str, Any], *, where: str = "object", name: str | None = None
) -> ObjectSpec:
    """Validate a parsed object description.

    Raises
    ------
    ConfigError : "N problems in object description WHERE:" then one ``dotted.path: message``
        per line, every problem at once.
    """
    probs = Problems("object description", where)
    spec = validate(ObjectSchema, dict(doc), what="object description", where=where, problems=probs)
    _raw_requirements(doc, probs)
    if spec is not None:
        _model_requirements(spec, probs)
    probs.raise_if_any()
    assert spec is not None
    stages: list[Stage] = []
    for i, st in enumerate(spec.stages):
        if st.items is None:
            items = [
                Item(
                    name=str(st.name or f"stage {i}"),
                    mass_kg=spec.mass_kg,
                    volume_m3=st.volume_m3,
                    **{f: float(getattr(st, f)) for f in _STAGE_ITEM_FIELDS},
                )
            ]
        else:
            items = [
                Item(
                    name=str(it.name or f"item {j}"),
                    **{f: float(getattr(it, f)) for f in _ITEM_FIELDS},
                )
                for j, it in enumerate(st.items)
            ]
        stages.append(
            Stage(
                name=str(st.name or f"stage {i}"),
                volume_m3=st.volume_m3,
                items=tuple(items),
                slam_area_m2=st.slam_area_m2,
                slam_coefficient=st.slam_coefficient or 0.0,
                waterline_area_m2=st.waterline_area_m2,
            )
        )
    ct = spec.crane_tip
    tz = np.arange(3.0, 14.0) if spec.tz_s is None else np.asarray(spec.tz_s, dtype=float)
    return ObjectSpec(
        name=str(spec.name or name or "object"),
        mass_kg=spec.mass_kg,
        lowering_speed_mps=spec.lowering_speed_mps,
        crane_tz_s=np.asarray(ct.tz_s, dtype=float),
        crane_motion=np.asarray(ct.motion_m, dtype=float),
        crane_velocity=np.asarray(ct.velocity_mps, dtype=float),
        crane_acceleration=np.asarray(ct.acceleration_mps2, dtype=float),
        stages=tuple(stages),
        crane_basis=ct.basis,
        rho_kg_m3=spec.rho_kg_m3,
        kinematics=spec.kinematics,
        duration_min=spec.duration_min,
        tz_s=tz,
        extrapolate=spec.extrapolate,
        source=where,
    )


def load_object(path: str | Path) -> ObjectSpec:
    """Read and validate an object TOML file (ConfigError naming the file and every bad field)."""
    path = Path(path)
    return object_from_mapping(
        read_toml(path, "object description"), where=str(path), name=path.stem
    )
