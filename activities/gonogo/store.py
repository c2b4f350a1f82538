"""Go/no-go on what the store holds: pick the forecast dataset and issue, fetch it and the recent NRT
data, decide.

Which forecast (docs/methods.md 11, "Which forecast a decision used"): the dataset the command
names, else the operation's ``forecast_dataset``, else the site's only forecast dataset that could
serve. A dataset *could serve* a decision at ``t`` (the decision time, or the ``issued`` time
asked for) when it holds an issue at or before ``t`` whose forecast reaches ``t``; where
several could (or none could and the site holds several), the decision is refused with their
names, never taken on a silent choice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pandas as pd

from wxops.activities.gonogo.decision import GoNoGo, decide
from wxops.activities.gonogo.ensemble import ensemble_mean
from wxops.activities.gonogo.model import Operation
from wxops.weather.errors import DataError, InputError
from wxops.weather.store import Store
from wxops.weather.timeaxis import as_utc

__all__ = [
    "select_issue",
    "choose_dataset",
    "describe_dataset",
    "DecisionInputs",
    "decision_inputs",
    "gonogo_from_store",
]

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


def describe_dataset(row: Any) -> str:
    """``'ens' (ensemble of 10 members, latest issue ...)``: a row of ``Store.forecast_issues``."""
    kind = "deterministic" if row.members <= 1 else f"ensemble of {row.members} members"
    return f"{row.dataset!r} ({kind}, latest issue {row.issued:%Y-%m-%dT%H:%MZ})"


def choose_dataset(
    store: Store,
    site: str,
    at: pd.Timestamp,
    *,
    dataset: str | None = None,
    name_with: str = "--dataset",
) -> str:
    """The forecast dataset a decision at ``at`` uses (module docstring): ``dataset`` when given (it
    must exist), else the only one that could serve; ``name_with`` says, in the refusal, how the
    caller names one (``--dataset``, ``forecast_dataset`` in a config)."""
    issues = store.forecast_issues(site)
    if issues.empty:
        raise DataError(
            f"site {site!r} has no forecast: ingest one (wxops ingest FILE --site {site} "
            "--kind forecast)"
        )
    names = sorted(issues["dataset"].unique())
    if dataset is not None:
        if dataset not in names:
            raise DataError(
                f"site {site!r} has no forecast dataset {dataset!r} (it has: "
                f"{', '.join(repr(n) for n in names)})"
            )
        return dataset
    if len(names) == 1:
        return str(names[0])
    older = issues[issues["issued"] <= at]
    latest = older.sort_values("issued").groupby("dataset", as_index=False).last()
    serving = latest[latest["end"] >= at]
    if len(serving) == 1:
        return str(serving["dataset"].iloc[0])
    if len(serving) > 1:
        which = ", ".join(describe_dataset(r) for r in serving.sort_values("dataset").itertuples())
        raise DataError(
            f"site {site!r} holds {len(serving)} forecast datasets that could serve a decision at "
            f"{at:%Y-%m-%dT%H:%MZ}: {which}; name one with {name_with} (or forecast_dataset in "
            "the operation file): a decision is never taken on a silent choice"
        )
    raise DataError(
        f"site {site!r} holds {len(names)} forecast datasets ({', '.join(repr(n) for n in names)}) "
        f"and none has an issue at or before {at:%Y-%m-%dT%H:%MZ} that reaches it; name one with "
        f"{name_with} (or forecast_dataset in the operation file)"
    )


@dataclass(frozen=True)
class DecisionInputs:
    """What a decision rests on: the decision time, the forecast dataset and issue and its series,
    recent NRT data (``members``: the ensemble's, empty for a deterministic forecast)."""

    now: pd.Timestamp
    issued: pd.Timestamp
    forecast: pd.DataFrame
    nrt: pd.DataFrame | None
    members: tuple[pd.DataFrame, ...] = ()
    dataset: str | None = None


def decision_inputs(
    store: Store,
    site: str,
    *,
    issued: str | None = "latest",
    now: Any = None,
    dataset: str | None = None,
    nrt: bool = True,
    name_with: str = "--dataset",
) -> DecisionInputs:
    """Fetch the forecast issue (``latest`` as of ``now``, default the clock) of the chosen dataset
    (:func:`choose_dataset`; ``name_with`` for its refusal) and the last day of NRT data."""
    now_ts = as_utc(now) if now is not None else pd.Timestamp.now(tz="UTC").floor("s")
    at = now_ts
    if issued is not None and str(issued) != "latest":
        at = select_issue(store, site, issued, now_ts, dataset)
    dataset = choose_dataset(store, site, at, dataset=dataset, name_with=name_with)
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
    fc.attrs["dataset"] = dataset
    # an ensemble's members carry their number; a deterministic forecast's one series none
    ens = len(members) > 1 or any(m.attrs.get("member") is not None for m in members)
    return DecisionInputs(now_ts, t_issue, fc, obs, tuple(members) if ens else (), dataset)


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

    ``dataset`` picks one forecast dataset (provider) when the site has several (default: the
    operation's ``forecast_dataset``; module docstring).
    """
    inp = decision_inputs(
        store, site, issued=issued, now=now, dataset=dataset or op.forecast_dataset
    )
    return decide(
        op,
        inp.forecast,
        start=start,
        now=inp.now,
        issued=inp.forecast.attrs.get("issued"),
        nrt=inp.nrt,
        max_age_h=max_age_h,
        members=list(inp.members) or None,
        dataset=inp.dataset,
    )
