"""What a fleet campaign is: the fleet file's schema and the objects it is validated into.

:class:`FleetFile` is the one validation layer's schema (:mod:`wxops.weather.validation`) of a
fleet TOML file (:mod:`wxops.activities.fleet.io` describes the keys and parses it): types,
unknown fields, bounds, defaults. :class:`Fleet` and :class:`Vessel` are what the parser builds
from a valid file and what the kernel (:mod:`wxops.activities.fleet.kernel`), its result and the
reports use (docs/methods.md 9); they know nothing of TOML.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field

from wxops.activities.network import Activity, Network
from wxops.weather.validation import FiniteFloat, NonNegativeFloat, PositiveFloat, Schema

__all__ = ["CO2_PER_T_FUEL", "STATES", "Fleet", "FleetFile", "Vessel"]

#: Vessel states of docs/methods.md 9, in the order columns and plots use.
STATES = ("port", "transit", "working", "waiting")
#: t CO2 per t of marine gas oil (IMO default emission factor).
CO2_PER_T_FUEL = 3.206
#: Bounds of a fleet file's money and fuel (docs/reliability.md): far above any vessel (the
#: dearest heavy-lift vessels cost a few million a day), low enough that a campaign's sums
#: stay finite and exact to the cent.
MAX_DAY_RATE = 1e9  # currency per day
MAX_MOBILISATION = 1e12  # currency
MAX_FUEL_T_PER_DAY = 1e5  # t per day
MAX_CO2_PER_T_FUEL = 10.0  # t CO2 per t fuel (marine fuels: about 3.1-3.2)
MAX_SPEED_KN = 100.0
MIN_SPEED_KN = 0.5  # the longest transit, 25,000 nm at 0.5 kn, is within MAX_HOURS
MAX_DISTANCE_NM = 25_000.0  # beyond half the Earth's circumference is no port of this site
MAX_HOURS = 87_660.0  # ten years, the bound of every duration the CLI takes
MAX_ITEMS = 10_000  # items of one campaign

DayRate = Annotated[NonNegativeFloat, Field(le=MAX_DAY_RATE)]
FuelRate = Annotated[NonNegativeFloat, Field(le=MAX_FUEL_T_PER_DAY)]


class _PerState(Schema):
    working: DayRate = 0.0
    waiting: DayRate = 0.0
    transit: DayRate = 0.0
    port: DayRate = 0.0


class _FuelPerState(Schema):
    working: FuelRate = 0.0
    waiting: FuelRate = 0.0
    transit: FuelRate = 0.0
    port: FuelRate = 0.0


class _Port(Schema):
    name: str = "port"
    distance_nm: Annotated[PositiveFloat, Field(le=MAX_DISTANCE_NM)]


class _Vessel(Schema):
    name: str = Field(min_length=1)
    role: str | None = None
    speed_kn: Annotated[PositiveFloat, Field(ge=MIN_SPEED_KN, le=MAX_SPEED_KN)]
    capacity: int | None = Field(default=None, ge=1)
    transit_limits: dict[str, FiniteFloat] | None = None
    transit_criterion: str | None = None
    transit_mode: Literal["interruptible", "continuous"] = "interruptible"
    transit_contingency_h: Annotated[NonNegativeFloat, Field(le=MAX_HOURS)] = 0.0
    rates: _PerState = _PerState()
    fuel_t_per_day: _FuelPerState = _FuelPerState()
    mobilisation: Annotated[NonNegativeFloat, Field(le=MAX_MOBILISATION)] = 0.0
    mobilisation_h: Annotated[NonNegativeFloat, Field(le=MAX_HOURS)] = 0.0
    co2_per_t_fuel: Annotated[PositiveFloat, Field(le=MAX_CO2_PER_T_FUEL)] | None = None


class _Items(Schema):
    count: int = Field(ge=1, le=MAX_ITEMS)
    load: dict[str, Any] = Field(default_factory=lambda: {"duration_h": 1.0})
    activity: list[dict[str, Any]] = Field(min_length=1)


class FleetFile(Schema):
    """A fleet file's top level: campaign, ``[port]``, ``[[vessel]]`` and ``[items]``."""

    name: str = Field(min_length=1)
    description: str | None = None
    currency: str = "EUR"
    tz: str | None = None
    contingency_h: Annotated[NonNegativeFloat, Field(le=MAX_HOURS)] | None = None
    mode: str | None = None
    wind_profile: dict[str, Any] | None = None
    deadline_h: Annotated[PositiveFloat, Field(le=MAX_HOURS)] | None = None
    co2_per_t_fuel: Annotated[PositiveFloat, Field(le=MAX_CO2_PER_T_FUEL)] = CO2_PER_T_FUEL
    port: _Port
    vessel: list[_Vessel] = Field(min_length=1)
    items: _Items


@dataclass(frozen=True)
class Vessel:
    """One vessel of a fleet (docs/methods.md 9).

    Attributes
    ----------
    name, role : the vessel's name and optional role (``with`` matches either).
    speed_kn : transit speed [kn].
    capacity : items per trip (None for an installation vessel fed by feeders).
    transit : the one-way transit as an activity, ``duration_h = distance_nm / speed_kn``
        (so ``ceil(distance / speed / dt)`` steps), interruptible by default.
    rates, fuel_t_per_day : per state (:data:`STATES`), per day [currency/day], [t/day].
    mobilisation : cost [currency]; mobilisation_h : delay from the start date [h].
    co2_per_t_fuel : emission factor [t CO2 / t fuel].
    """

    name: str
    role: str | None
    speed_kn: float
    capacity: int | None
    transit: Activity
    rates: dict[str, float]
    fuel_t_per_day: dict[str, float]
    mobilisation: float
    mobilisation_h: float
    co2_per_t_fuel: float


@dataclass(frozen=True)
class Fleet:
    """A validated fleet campaign: vessels, port, ``n_items`` items, load activity, item network.

    ``items`` is a chain (a vessel does one activity at a time); ``with_`` maps item
    activity names to the vessel name/role that must be alongside. ``feeders`` are the
    indices of vessels some ``with`` names (they carry the items to an installation vessel
    that stays at site); ``installers`` the others.
    """

    name: str
    currency: str
    port_name: str
    distance_nm: float
    vessels: tuple[Vessel, ...]
    n_items: int
    load: Activity
    items: Network
    with_: dict[str, str] = field(default_factory=dict)
    tz: str | None = None
    deadline_h: float | None = None
    source: Path | None = None

    @property
    def feeders(self) -> tuple[int, ...]:
        groups = set(self.with_.values())
        return tuple(i for i, v in enumerate(self.vessels) if v.name in groups or v.role in groups)

    @property
    def installers(self) -> tuple[int, ...]:
        return tuple(sorted(set(range(len(self.vessels))) - set(self.feeders)))

    @property
    def carriers(self) -> tuple[int, ...]:
        """Vessels that load items in port: the feeders if any, else every vessel."""
        return self.feeders or tuple(range(len(self.vessels)))

    def variables(self) -> set[str]:
        """Canonical variables the fleet's limits need (load, transits, item network)."""
        return self.network().variables()

    def with_site(self, lat: float | None, lon: float | None, site: str | None = None) -> Fleet:
        """The fleet with the site's coordinates in every daylight calendar (load, transits,
        item network), as :meth:`Network.with_site` does for a network (docs/methods.md 8, 9).

        Raises
        ------
        ConfigError : an activity works in daylight and the site has no coordinates.
        """
        from dataclasses import replace

        if not self.network().needs_coordinates():
            return self
        # network() lists load, the transits in vessel order, then the item network
        acts = self.network().with_site(lat, lon, site).activities  # raises, naming them
        nv = len(self.vessels)
        items = replace(self.items, activities=tuple(acts[1 + nv :]))
        vessels = tuple(replace(v, transit=t) for v, t in zip(self.vessels, acts[1 : 1 + nv]))
        return replace(self, load=acts[0], items=items, vessels=vessels)

    def network(self) -> Network:
        """Every activity of the fleet (load, transits, item network) as one network, for the
        columns it needs from the record (:func:`wxops.activities.record.record_frame`)."""
        acts = (self.load, *(v.transit for v in self.vessels), *self.items.activities)
        return Network(
            name=self.name,
            activities=acts,
            source=self.source,
            table_variables=dict(self.items.table_variables),
        )
