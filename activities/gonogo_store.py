"""Go/no-go on what the store holds: pick the forecast issue, fetch it and the recent NRT data, decide."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pandas as pd

from wxops.activities.gonogo import GoNoGo, decide, ensemble_mean
from wxops.activities.operation_model import Operation
from wxops.weather.errors import DataError, InputError
from wxops.weather.store import Store
from wxops.weather.timeaxis import as_utc

__all__ = ["select_issue", "DecisionInputs", "decision_inputs", "gonogo_from_store"]

#: how far back near-real-time observations are compared with the forecast [h]
NRT_LOOKBACK_H = 24.0


def select_issue(
    store: Store, site: str, issued: str | None, now: pd.Timestamp, dataset: str | None = None
) -> pd.Timestamp:
    """The forecast issue to decide on: ``latest`` = the latest issued at or before ``now``, else the ISO time."""
    issues = store.forecast_issues(site, dataset=dataset)
    if issues.empty:
        raise DataError(
            f"site {site!r} has no forecast: ingest one (wxops ingest FILE --site {site} "
            "--kind forecast)"
        )
    if issued is None or str(issued) == "latest":
        older = issues[issues["issued"] <= now]
        if older.empty:
            raise DataError(
                f"site {site!r} has no forecast issued at or before {now:%Y-%m-%dT%H:%M:%SZ}"
                f" (first issue {issues['issued'].min():%Y-%m-%dT%H:%M:%SZ})"
            )
        return pd.Timestamp(older["issued"].max())
    try:
        return as_utc(issued)
    except (ValueError, TypeError) as exc:
        raise InputError(f"issued {issued!r}: neither 'latest' nor an ISO time") from exc


@dataclass(frozen=True)
class DecisionInputs:
    """What a decision rests on: the decision time, the forecast issue and its series, recent NRT data."""

    now: pd.Timestamp
    issued: pd.Timestamp
    forecast: pd.DataFrame
    nrt: pd.DataFrame | None
    members: tuple[pd.DataFrame, ...] = ()


def decision_inputs(
    store: Store,
    site: str,
    *,
    issued: str | None = "latest",
    now: Any = None,
    dataset: str | None = None,
    nrt: bool = True,
) -> DecisionInputs:
    """Fetch the forecast issue (``latest`` as of ``now``, default the clock) and the last day of NRT data."""
    now_ts = as_utc(now) if now is not None else pd.Timestamp.now(tz="UTC").floor("s")
    t_issue = select_issue(store, site, issued, now_ts, dataset)
    members = store.forecast_members(site, t_issue, dataset=dataset)
    fc = ensemble_mean(members)  # the one member of a deterministic forecast
    obs = None
    if nrt:
        try:
            obs = store.series(
                site,
                kind="nrt",
                start=now_ts - pd.Timedelta(hours=NRT_LOOKBACK_H),
                end=now_ts,
                regular=False,
            )
        except DataError:
            obs = None  # no NRT dataset at the site: nothing to compare
    return DecisionInputs(now_ts, t_issue, fc, obs, tuple(members) if len(members) > 1 else ())


def gonogo_from_store(
    store: Store,
    site: str,
    op: Operation,
    *,
    issued: str | None = "latest",
    start: Any = None,
    now: Any = None,
    max_age_h: float | None = None,
    dataset: str | None = None,
) -> GoNoGo:
    """Go/no-go of ``op`` on the site's forecast issue (and its NRT data, if any).

    ``dataset`` picks one forecast dataset (provider) when the site has several.
    """
    inp = decision_inputs(store, site, issued=issued, now=now, dataset=dataset)
    return decide(
        op,
        inp.forecast,
        start=start,
        now=inp.now,
        issued=inp.forecast.attrs.get("issued"),
        nrt=inp.nrt,
        max_age_h=max_age_h,
        members=list(inp.members) or None,
    )
