"""Tidal fits and predictions in the store (namespace ``tide``, docs/tides.md).

Tables (migrations :data:`TIDE_MIGRATIONS`, applied by :func:`ready` when the tide layer
first uses a store, so a data-only store never gets them):

- ``tide_fits``: one row per fit: the site and dataset fitted, the variable, datum, latitude,
  span, samples, step, mean level, reference time, residual standard deviation and the UTide
  options and version.
- ``tide_constituents``: the constituents of each fit (name, frequency, amplitude and Greenwich
  phase with their 95 % intervals, SNR, PE, UTide's index).
- ``tide_predictions``: which datasets hold a predicted tide, from which fit (and, for a
  pairing, onto which wave dataset), with the counts of steps whose level is measured, the
  predicted tide plus the record's surge, or the tide alone.

A predicted tide is a dataset of kind ``hindcast`` (the store's kinds are fixed by a CHECK
constraint; a tide predicted from constituents is a model reconstruction like a hindcast) whose
``provider`` says where it came from and whose ``tide_predictions`` row marks it as predicted.
The residual ``surge = water_level - tide`` of a fitted water level is stored beside it, in the
same dataset's ``tide`` and ``surge`` columns.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.choices import TIDE_VARIABLES
from wxops.weather.errors import DataError, InputError
from wxops.weather.ingest import check_name, write_samples
from wxops.weather.store import Store, register_migrations
from wxops.weather.tide.harmonics import CONSTITUENT_COLUMNS, TideFit, fit_tide
from wxops.weather.tide.predict import predict_tide
from wxops.weather.timeaxis import utc_naive

__all__ = [
    "TIDE",
    "TIDE_MIGRATIONS",
    "ready",
    "fit_site",
    "save_fit",
    "load_fit",
    "fits",
    "store_prediction",
    "pair_tide",
    "PairResult",
    "FITTED_VARIABLES",
]

#: the tide layer's namespace in the store's ``schema_migrations``
TIDE = "tide"
#: variables a tidal fit takes (``wxops tide fit --variable``)
FITTED_VARIABLES = TIDE_VARIABLES

TIDE_MIGRATIONS: list[tuple[int, str, str]] = [
    (
        1,
        "tidal fits, constituents and predictions",
        """
CREATE SEQUENCE tide_fit_id_seq START 1;
CREATE TABLE tide_fits (
    fit_id        INTEGER PRIMARY KEY DEFAULT nextval('tide_fit_id_seq'),
    site_id       INTEGER NOT NULL,
    dataset_id    INTEGER NOT NULL,   -- the record fitted
    variable      VARCHAR NOT NULL,
    datum         VARCHAR,
    lat           DOUBLE NOT NULL,
    first_time    TIMESTAMP NOT NULL,
    last_time     TIMESTAMP NOT NULL,
    n             BIGINT NOT NULL,
    step_s        DOUBLE,
    mean          DOUBLE NOT NULL,    -- Z0 [m]
    reftime       DOUBLE NOT NULL,    -- UTide's reference time [day number]
    residual_std  DOUBLE,
    surge_stored  BOOLEAN NOT NULL,   -- tide and surge written beside the record's level
    options       JSON,
    utide_version VARCHAR,
    created_at    TIMESTAMP NOT NULL
);
CREATE TABLE tide_constituents (
    fit_id         INTEGER NOT NULL,
    name           VARCHAR NOT NULL,
    lind           INTEGER NOT NULL,
    frequency_cph  DOUBLE NOT NULL,
    amplitude      DOUBLE NOT NULL,
    amplitude_ci   DOUBLE,
    phase_deg      DOUBLE NOT NULL,
    phase_ci_deg   DOUBLE,
    snr            DOUBLE,
    pe             DOUBLE,
    PRIMARY KEY (fit_id, name)
);
CREATE TABLE tide_predictions (
    dataset_id   INTEGER PRIMARY KEY,
    fit_id       INTEGER NOT NULL,
    waves_id     INTEGER,             -- the wave dataset a pairing copied (NULL: tide only)
    n_measured   BIGINT,
    n_surge      BIGINT,
    n_tide_only  BIGINT,
    created_at   TIMESTAMP NOT NULL
);
""",
    )
]

register_migrations(TIDE, TIDE_MIGRATIONS)


def ready(store: Store) -> Store:
    """The store with the tide layer's tables (applied on first use)."""
    store.require(TIDE)
    return store


def _stated_datum(store: Store, dataset_id: int, variable: str) -> str | None:
    """The datum the dataset's sources state for ``variable`` (the readers record it)."""
    for (text,) in store.con.execute(
        "SELECT variables FROM sources WHERE dataset_id = ? ORDER BY source_id", [dataset_id]
    ).fetchall():
        info = json.loads(text or "{}").get(variable) or {}
        if info.get("datum"):
            return str(info["datum"])
    return None


def fit_site(
    store: Store,
    site: str,
    *,
    variable: str = "water_level",
    dataset: str | None = None,
    kind: str | None = None,
    datum: str | None = None,
    lat: float | None = None,
    start: Any = None,
    end: Any = None,
    save: bool = True,
) -> TideFit:
    """Fit a site's record (:func:`~wxops.weather.tide.harmonics.fit_tide`) and store the result.

    Parameters
    ----------
    store : an open store (writable when ``save``).
    site, dataset, kind : the record (see :meth:`Store.resolve_dataset`).
    variable : ``water_level`` (default) or ``current_speed``.
    datum : the datum of the levels; default what the file stated (``not stated`` otherwise).
    lat : latitude [deg N]; default the site's.
    start, end : fit only this part of the record (UTC, inclusive).
    save : store the constituents, and for a water level the tide and the residual ``surge``
        beside the measured level (one transaction).

    Returns
    -------
    The :class:`TideFit` (with ``fit_id`` when saved).
    """
    if variable not in FITTED_VARIABLES:
        raise InputError(f"cannot fit tides to {variable!r}: one of {', '.join(FITTED_VARIABLES)}")
    ds = store.resolve_dataset(site, kind=kind, dataset=dataset)
    s = store.series(site, [variable], start, end, dataset=ds["name"], kind=ds["kind"])
    lat = ds["site"]["lat"] if lat is None else lat
    if lat is None:
        raise InputError(
            f"site {site!r} has no latitude: give the gauge's with --lat (nodal corrections)"
        )
    if datum is None:  # the datum a user stated for an earlier fit of this record, else the file's
        before = None
        if TIDE in store.schema_versions:
            before = store.one(
                "SELECT datum FROM tide_fits WHERE dataset_id = ? AND variable = ? "
                "ORDER BY fit_id DESC LIMIT 1",
                [ds["dataset_id"], variable],
            )
        datum = (before[0] if before else None) or _stated_datum(store, ds["dataset_id"], variable)
        datum = datum or "not stated"
    fit = fit_tide(s[variable], lat=float(lat), variable=variable, datum=datum, site=site)
    if save:
        ready(store)
        with store.transaction():
            fit.fit_id = save_fit(
                store, fit, site_id=ds["site"]["site_id"], dataset_id=ds["dataset_id"]
            )
            if variable == "water_level":
                level = s[variable].dropna()
                tide = predict_tide(fit, level.index)
                frame = pd.DataFrame(
                    {"tide": tide, "surge": level.to_numpy() - tide}, index=level.index
                )
                write_samples(
                    store,
                    ds["dataset_id"],
                    frame,
                    on_conflict="replace",
                    source=f"tide fit {fit.fit_id} of {site}",
                )
                store.con.execute(
                    "UPDATE tide_fits SET surge_stored = true WHERE fit_id = ?", [fit.fit_id]
                )
    return fit


def save_fit(store: Store, fit: TideFit, *, site_id: int, dataset_id: int) -> int:
    """Insert a fit and its constituents (inside the caller's transaction); its ``fit_id``."""
    ready(store)
    row = store.one(
        """
        INSERT INTO tide_fits (site_id, dataset_id, variable, datum, lat, first_time, last_time, n,
                               step_s, mean, reftime, residual_std, surge_stored, options,
                               utide_version, created_at)
        VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, false, ?, ?, now() AT TIME ZONE 'UTC')
        RETURNING fit_id""",
        [
            site_id,
            dataset_id,
            fit.variable,
            fit.datum,
            fit.lat,
            utc_naive(fit.start),
            utc_naive(fit.end),
            fit.n,
            fit.step_h * 3600.0 if np.isfinite(fit.step_h) else None,
            fit.mean,
            fit.reftime,
            fit.residual_std if np.isfinite(fit.residual_std) else None,
            json.dumps(fit.options),
            fit.utide_version,
        ],
    )
    assert row is not None
    fit_id = int(row[0])
    c = fit.constituents
    rows = pd.DataFrame(
        {
            "fit_id": fit_id,
            "name": c["name"].astype(str),
            "lind": c["lind"].astype(np.int64),
            "frequency_cph": c["frequency_cph"],
            "amplitude": c["amplitude_m"],
            "amplitude_ci": c["amplitude_ci_m"],
            "phase_deg": c["phase_deg"],
            "phase_ci_deg": c["phase_ci_deg"],
            "snr": c["snr"].replace([np.inf, -np.inf], np.nan),
            "pe": c["pe"],
        }
    )
    store.con.register("tide_constituents_view", rows)
    try:
        store.con.execute("INSERT INTO tide_constituents SELECT * FROM tide_constituents_view")
    finally:
        store.con.unregister("tide_constituents_view")
    return fit_id


def fits(store: Store, site: str | None = None) -> pd.DataFrame:
    """The stored fits (newest last): ``fit_id``, ``site``, ``dataset``, ``variable``, ``datum``, span."""
    ready(store)
    where, params = ("WHERE s.name = ?", [site]) if site is not None else ("", [])
    df = store.con.execute(
        f"""
        SELECT f.fit_id, s.name AS site, d.name AS dataset, f.variable, f.datum, f.lat,
               f.first_time AS start, f.last_time AS "end", f.n, f.residual_std, f.created_at
        FROM tide_fits f JOIN sites s USING (site_id) JOIN datasets d USING (dataset_id)
        {where} ORDER BY f.fit_id""",
        params,
    ).df()
    return df


def load_fit(
    store: Store, site: str, *, variable: str = "water_level", fit_id: int | None = None
) -> TideFit:
    """The site's latest stored fit of ``variable`` (or fit ``fit_id``); DataError when none."""
    ready(store)
    info = store.site(site)
    sql = (
        "SELECT fit_id, variable, datum, lat, first_time, last_time, n, step_s, mean, reftime, "
        "residual_std, options, utide_version FROM tide_fits WHERE site_id = ?"
    )
    params: list[Any] = [info["site_id"]]
    if fit_id is not None:
        sql += " AND fit_id = ?"
        params.append(int(fit_id))
    else:
        sql += " AND variable = ?"
        params.append(variable)
    row = store.one(sql + " ORDER BY fit_id DESC LIMIT 1", params)
    if row is None:
        what = f"fit {fit_id}" if fit_id is not None else f"tidal fit of {variable}"
        raise DataError(
            f"site {site!r} has no {what}: run 'wxops tide fit {site}' on its water-level record"
        )
    (fid, var, datum, lat, t0, t1, n, step_s, mean, reftime, std, options, version) = row
    c = store.con.execute(
        """
        SELECT name, frequency_cph, amplitude AS amplitude_m, amplitude_ci AS amplitude_ci_m,
               phase_deg, phase_ci_deg, coalesce(snr, 'inf'::DOUBLE) AS snr, pe, lind
        FROM tide_constituents WHERE fit_id = ? ORDER BY pe DESC, name""",
        [fid],
    ).df()
    frq = c["frequency_cph"].to_numpy(dtype=float)
    c["period_h"] = np.where(frq > 0, 1.0 / np.where(frq > 0, frq, 1.0), np.inf)
    c["lind"] = c["lind"].astype(int)
    return TideFit(
        constituents=c[list(CONSTITUENT_COLUMNS)].reset_index(drop=True),
        mean=float(mean),
        reftime=float(reftime),
        lat=float(lat),
        variable=str(var),
        datum=str(datum),
        start=pd.Timestamp(t0).tz_localize("UTC"),
        end=pd.Timestamp(t1).tz_localize("UTC"),
        n=int(n),
        step_h=float(step_s) / 3600.0 if step_s is not None else float("nan"),
        residual_std=float(std) if std is not None else float("nan"),
        options=json.loads(options or "{}"),
        utide_version=str(version or ""),
        site=site,
        fit_id=int(fid),
    )


def _new_dataset(
    store: Store, site_id: int, site: str, name: str, provider: str, step_s: float | None
) -> int:
    if store.one("SELECT 1 FROM datasets WHERE site_id = ? AND name = ?", [site_id, name]):
        raise DataError(f"site {site!r} already has a dataset {name!r}: choose another name")
    row = store.one(
        "INSERT INTO datasets (site_id, name, kind, provider, step_s) VALUES (?, ?, 'hindcast', ?, ?) "
        "RETURNING dataset_id",
        [site_id, name, provider, step_s],
    )
    assert row is not None
    return int(row[0])


def store_prediction(store: Store, fit: TideFit, times: pd.DatetimeIndex, *, name: str) -> int:
    """Store the fit's predicted tide at ``times`` as dataset ``name`` of the fit's site.

    The dataset (kind ``hindcast``, marked in ``tide_predictions``) holds ``tide`` and
    ``water_level`` (equal: a prediction knows no surge). Returns its ``dataset_id``.
    """
    name = check_name("dataset", name)
    if fit.fit_id is None:
        raise DataError("store the fit before its predictions (fit_id is None)")
    ready(store)
    info = store.site(fit.site)
    h = predict_tide(fit, times)
    frame = pd.DataFrame({"water_level": h, "tide": h}, index=pd.DatetimeIndex(times))
    step = np.diff(pd.DatetimeIndex(times).as_unit("ns").asi8)
    step_s = float(np.median(step)) / 1e9 if len(step) else None
    with store.transaction():
        new_id = _new_dataset(
            store,
            info["site_id"],
            fit.site,
            name,
            f"tide predicted from fit {fit.fit_id} of {fit.site} (UTide constituents, datum {fit.datum})",
            step_s,
        )
        write_samples(store, new_id, frame, on_conflict="error", source=f"tide {name}", fresh=True)
        store.con.execute(
            "INSERT INTO tide_predictions VALUES (?, ?, NULL, 0, 0, ?, now() AT TIME ZONE 'UTC')",
            [new_id, fit.fit_id, len(frame)],
        )
    return new_id


@dataclass
class PairResult:
    """What :func:`pair_tide` stored: counts per source of the level, the distance, warnings."""

    site: str
    name: str
    tide_site: str
    fit_id: int
    waves: str
    n_steps: int
    n_measured: int
    n_surge: int
    n_tide_only: int
    distance_km: float | None
    variables: list[str]
    warnings: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        """Plain values for JSON."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _distance_km(a: dict[str, Any], b: dict[str, Any]) -> float | None:
    if None in (a.get("lat"), a.get("lon"), b.get("lat"), b.get("lon")):
        return None
    p1, p2 = np.deg2rad(a["lat"]), np.deg2rad(b["lat"])
    dl = np.deg2rad(b["lon"] - a["lon"])
    h = np.sin((p2 - p1) / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dl / 2) ** 2
    return float(2 * 6371.0088 * np.arcsin(np.sqrt(h)))


def pair_tide(
    store: Store,
    tide_site: str,
    *,
    onto: str,
    name: str,
    waves: str | None = None,
    fit_id: int | None = None,
) -> PairResult:
    """Store at ``onto`` a dataset ``name``: its wave record plus a water level from a tidal fit.

    The new dataset lies on the wave dataset's stored times and holds its variables as stored,
    plus ``tide`` (predicted from ``tide_site``'s fit at each time) and ``water_level``: the
    measured level where the wave dataset or the fitted record holds one at that exact time,
    else the predicted tide plus the record's surge where the fitted record has a surge, else
    the predicted tide alone (the surge unknown, taken as zero: counted as ``n_tide_only``), and
    ``surge`` where known. METHODS 15: in a simulation over the record the water level is the
    predicted tide plus the record's surge, or the measured level where present.

    Parameters
    ----------
    store : a writable store.
    tide_site : the site whose stored fit predicts the tide (a documented pairing when it is
        not ``onto`` itself: the distance is reported).
    onto : the site holding the waves.
    name : the new dataset's name; analyses and simulations take it with ``--dataset NAME``.
    waves : the wave dataset (default: the site's one hindcast/measured dataset).
    fit_id : a particular stored fit (default the latest water-level fit of ``tide_site``).
    """
    name = check_name("dataset", name)
    fit = load_fit(store, tide_site, fit_id=fit_id)
    if fit.variable != "water_level":
        raise DataError(f"fit {fit.fit_id} of {tide_site!r} is of {fit.variable}, not water_level")
    ready(store)
    info_w = store.site(onto)
    if store.one(
        "SELECT 1 FROM datasets WHERE site_id = ? AND name = ?", [info_w["site_id"], name]
    ):
        raise DataError(f"site {onto!r} already has a dataset {name!r}: choose another name")
    if waves is None:  # the site's one observed dataset that is not itself a tide prediction
        own = [
            r[0]
            for r in store.con.execute(
                "SELECT name FROM datasets WHERE site_id = ? AND kind IN ('hindcast', 'measured') "
                "AND dataset_id NOT IN (SELECT dataset_id FROM tide_predictions) ORDER BY name",
                [info_w["site_id"]],
            ).fetchall()
        ]
        if len(own) > 1:
            raise DataError(
                f"site {onto!r} has several wave datasets ({', '.join(own)}): choose one with --waves"
            )
        waves = own[0] if own else None
    w_ds = store.resolve_dataset(onto, dataset=waves)
    w = store.series(onto, None, dataset=w_ds["name"], kind=w_ds["kind"], regular=False, qc=False)
    if w.empty:
        raise DataError(f"dataset {w_ds['name']!r} of site {onto!r} holds no samples")
    idx = pd.DatetimeIndex(w.index)
    tide = predict_tide(fit, idx)
    measured = (
        w["water_level"].to_numpy(dtype=float) if "water_level" in w else np.full(len(w), np.nan)
    )
    surge = np.full(len(w), np.nan)
    fit_ds = store.one("SELECT dataset_id FROM tide_fits WHERE fit_id = ?", [fit.fit_id])
    assert fit_ds is not None
    rec_name = store.one("SELECT name FROM datasets WHERE dataset_id = ?", [fit_ds[0]])
    assert rec_name is not None
    rec = store.series(tide_site, None, dataset=rec_name[0], qc=True, regular=False)
    if "surge" in rec and "water_level" in rec:
        r = rec.reindex(idx)  # exact times only: no interpolation
        rec_level = r["water_level"].to_numpy(dtype=float)
        measured = np.where(np.isfinite(measured), measured, rec_level)
        surge = r["surge"].to_numpy(dtype=float)
    have_m = np.isfinite(measured)
    have_s = ~have_m & np.isfinite(surge)
    level = np.where(have_m, measured, np.where(have_s, tide + surge, tide))
    surge = np.where(have_m, measured - tide, surge)
    frame = w.drop(columns=[c for c in ("water_level", "tide", "surge") if c in w]).copy()
    frame["water_level"] = level
    frame["tide"] = tide
    frame["surge"] = surge
    n_m, n_s = int(have_m.sum()), int(have_s.sum())
    n_t = len(w) - n_m - n_s
    warnings = []
    if n_t:
        warnings.append(
            f"{n_t} of {len(w)} steps have no measured level and no surge of the record: their "
            f"water level is the predicted tide alone (surge taken as zero)"
        )
    info_t = store.site(tide_site)
    dist = _distance_km(info_w, info_t) if onto != tide_site else 0.0
    with store.transaction():
        new_id = _new_dataset(
            store,
            info_w["site_id"],
            onto,
            name,
            f"{w_ds['name']} with the tide of {tide_site} (fit {fit.fit_id}, datum {fit.datum})",
            w_ds["step_s"],
        )
        write_samples(store, new_id, frame, on_conflict="error", source=f"tide {name}", fresh=True)
        store.con.execute(
            "INSERT INTO tide_predictions VALUES (?, ?, ?, ?, ?, ?, now() AT TIME ZONE 'UTC')",
            [new_id, fit.fit_id, w_ds["dataset_id"], n_m, n_s, n_t],
        )
    return PairResult(
        site=onto,
        name=name,
        tide_site=tide_site,
        fit_id=int(fit.fit_id or 0),
        waves=w_ds["name"],
        n_steps=len(w),
        n_measured=n_m,
        n_surge=n_s,
        n_tide_only=n_t,
        distance_km=dist,
        variables=list(frame.columns),
        warnings=warnings,
    )
