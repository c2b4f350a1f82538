"""Complete a measured series from a hindcast of the same site: a derived, spliced dataset (docs/methods.md 6).

The spliced dataset lies on the primary's regular grid over the primary's span. At each step
and for each variable it holds the primary's value when that value is present and passes QC,
else the fill's value at exactly that time (no interpolation in time), else nothing. Which
dataset each stored value came from is recorded per step and variable (table
``sample_origins``), and the splice itself (sources, variables, agreement on the overlap) in
``splices``; ``wxops info`` reports the counts per source.

On the overlap (steps where both have a valid value) the agreement is measured per variable:
``mean_diff`` (fill minus primary; for directions the mean signed angular difference in
[-180, 180)), ``rmse``, and the Pearson ``corr`` (not for directions). The fill is flagged
``systematic`` when ``|mean_diff|`` exceeds :data:`BIAS_FRACTION` of the primary's standard
deviation on the overlap (directions: :data:`BIAS_DEG`), or when ``corr`` is below
:data:`MIN_CORR`: completing a record from a source that reads differently shifts the
statistics, so the caller is told.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError
from wxops.weather.ingest import check_name, write_samples
from wxops.weather.store import Store
from wxops.weather.variables import VARIABLES

__all__ = [
    "splice",
    "splice_origins",
    "SpliceResult",
    "overlap_stats",
    "BIAS_FRACTION",
    "BIAS_DEG",
    "MIN_CORR",
]

#: a mean difference above this fraction of the primary's standard deviation is systematic
BIAS_FRACTION = 0.1
#: a mean angular difference above this is systematic [deg]
BIAS_DEG = 10.0
#: a correlation below this on the overlap is flagged
MIN_CORR = 0.8
#: overlap steps needed before agreement is judged
MIN_OVERLAP = 10

_DIRECTIONS = {"wave_dir", "wind_dir", "current_dir"}


@dataclass
class SpliceResult:
    """What a splice stored: one row per variable in :attr:`table`, and the warnings to show."""

    site: str
    name: str
    kind: str
    primary: str
    fill: str
    n_steps: int
    table: pd.DataFrame
    warnings: list[str] = field(default_factory=list)


def overlap_stats(
    primary: np.ndarray, fill: np.ndarray, *, circular: bool = False
) -> dict[str, Any]:
    """Agreement of two aligned series where both are present.

    Returns ``overlap_n``, ``mean_diff`` (fill - primary), ``rmse``, ``corr`` (None for circular
    variables or fewer than 3 points) and ``systematic`` (see the module docstring).
    """
    p, f = np.asarray(primary, dtype=float), np.asarray(fill, dtype=float)
    both = np.isfinite(p) & np.isfinite(f)
    n = int(both.sum())
    out: dict[str, Any] = {
        "overlap_n": n,
        "mean_diff": None,
        "rmse": None,
        "corr": None,
        "systematic": False,
    }
    if n == 0:
        return out
    d = f[both] - p[both]
    if circular:
        d = (d + 180.0) % 360.0 - 180.0
    out["mean_diff"] = float(d.mean())
    out["rmse"] = float(np.sqrt(np.mean(d * d)))
    if not circular and n >= 3 and p[both].std() > 0 and f[both].std() > 0:
        out["corr"] = float(np.corrcoef(p[both], f[both])[0, 1])
    if n >= MIN_OVERLAP:
        limit = BIAS_DEG if circular else BIAS_FRACTION * float(p[both].std())
        biased = abs(out["mean_diff"]) > limit
        weak = out["corr"] is not None and out["corr"] < MIN_CORR
        out["systematic"] = bool(biased or weak)
    return out


def splice(
    store: Store,
    site: str,
    *,
    primary: str,
    fill: str,
    name: str,
    variables: list[str] | None = None,
) -> SpliceResult:
    """Store dataset ``name`` of ``site``: ``primary`` completed from ``fill`` (one transaction).

    Parameters
    ----------
    store : an open, writable store.
    site : the site holding both datasets.
    primary : the measured dataset to complete (its grid and span are the result's).
    fill : the dataset (a hindcast of the same site) its missing values come from.
    name : the new dataset's name (must not exist yet); analyses take it with ``--dataset NAME``.
    variables : canonical variables to splice (default: every variable of the primary).

    Returns
    -------
    :class:`SpliceResult` with, per variable, ``n_primary``, ``n_fill``, ``n_missing``
    (steps), and the overlap agreement of :func:`overlap_stats`.
    """
    name = check_name("dataset", name)
    p_ds = store.resolve_dataset(site, dataset=primary)
    f_ds = store.resolve_dataset(site, dataset=fill)
    if p_ds["dataset_id"] == f_ds["dataset_id"]:
        raise DataError(f"--primary and --fill are the same dataset {primary!r}")
    site_id = p_ds["site"]["site_id"]
    if store.one("SELECT 1 FROM datasets WHERE site_id = ? AND name = ?", [site_id, name]):
        raise DataError(f"site {site!r} already has a dataset {name!r}: choose another name")
    if not p_ds["step_s"]:
        raise DataError(f"dataset {primary!r} has no regular step (fewer than two samples)")
    p = store.series(site, variables, dataset=primary, regular=True, qc=True)
    wanted = list(p.columns)
    f_all = store.series(site, None, dataset=fill, regular=False, qc=True)
    shared = [v for v in wanted if v in f_all.columns]
    if not shared:
        raise DataError(
            f"dataset {fill!r} holds none of {', '.join(wanted)}; it has {', '.join(f_all.columns)}"
        )
    f = f_all.reindex(index=p.index, columns=wanted)  # exact times only: no interpolation
    if not f[shared].notna().to_numpy().any() and len(f_all):
        raise DataError(
            f"no time of dataset {fill!r} falls on a step of {primary!r} "
            f"(step {p_ds['step_s'] / 3600:g} h from {p.index[0].isoformat()})"
        )
    pv, fv = p.to_numpy(dtype=float), f.to_numpy(dtype=float)
    have_p, have_f = np.isfinite(pv), np.isfinite(fv)
    values = np.where(have_p, pv, fv)
    origin = np.where(have_p, p_ds["dataset_id"], np.where(have_f, f_ds["dataset_id"], 0))
    keep = np.isfinite(values).any(axis=1)
    frame = pd.DataFrame(values[keep], index=p.index[keep], columns=wanted)

    rows, warnings = [], []
    for j, v in enumerate(wanted):
        stats = overlap_stats(pv[:, j], fv[:, j], circular=v in _DIRECTIONS)
        rows.append(
            {
                "variable": v,
                "n_primary": int(have_p[:, j].sum()),
                "n_fill": int((~have_p[:, j] & have_f[:, j]).sum()),
                "n_missing": int((~have_p[:, j] & ~have_f[:, j]).sum()),
                **stats,
            }
        )
        if stats["systematic"]:
            units = "deg" if v in _DIRECTIONS else VARIABLES[v].units
            corr = "" if stats["corr"] is None else f", correlation {stats['corr']:.2f}"
            warnings.append(
                f"{v}: {fill!r} differs systematically from {primary!r} on the overlap (mean "
                f"difference {stats['mean_diff']:+.3g} {units}{corr}, {stats['overlap_n']} steps): "
                f"the filled steps carry that difference"
            )
    table = pd.DataFrame(rows)

    with store.transaction():
        new_id = store.row(
            "INSERT INTO datasets (site_id, name, kind, provider, step_s) VALUES (?, ?, ?, ?, ?) RETURNING dataset_id",
            [site_id, name, p_ds["kind"], f"splice of {primary} with {fill}", p_ds["step_s"]],
        )[0]
        write_samples(
            store, new_id, frame, on_conflict="error", source=f"splice {name}", fresh=True
        )
        t = p.index[keep].tz_localize(None).as_unit("us")
        o = origin[keep]
        present = o != 0
        long = pd.DataFrame(
            {
                "time": np.repeat(t.to_numpy(), len(wanted))[present.ravel()],
                "variable": np.tile(np.array(wanted, dtype=object), len(t))[present.ravel()],
                "origin_id": o.ravel()[present.ravel()].astype(np.int64),
            }
        )
        store.con.register("splice_origins_view", long)
        try:
            store.con.execute(
                "INSERT INTO sample_origins SELECT ?, time, variable, origin_id FROM splice_origins_view",
                [new_id],
            )
        finally:
            store.con.unregister("splice_origins_view")
        overlap = {
            r["variable"]: {
                k: r[k] for k in ("overlap_n", "mean_diff", "rmse", "corr", "systematic")
            }
            for r in rows
        }
        store.con.execute(
            "INSERT INTO splices VALUES (?, ?, ?, ?, ?, now() AT TIME ZONE 'UTC')",
            [
                new_id,
                p_ds["dataset_id"],
                f_ds["dataset_id"],
                json.dumps(wanted),
                json.dumps(overlap),
            ],
        )
    return SpliceResult(
        site=site,
        name=name,
        kind=p_ds["kind"],
        primary=primary,
        fill=fill,
        n_steps=int(keep.sum()),
        table=table,
        warnings=warnings,
    )


def splice_origins(store: Store, dataset_id: int) -> dict[str, dict[str, int]] | None:
    """Per variable, how many stored steps came from each source dataset (``None``: not a splice)."""
    row = store.one("SELECT primary_id, fill_id FROM splices WHERE dataset_id = ?", [dataset_id])
    if row is None:
        return None
    names = dict(
        store.con.execute(
            "SELECT dataset_id, name FROM datasets WHERE dataset_id IN (?, ?)", [row[0], row[1]]
        ).fetchall()
    )
    out: dict[str, dict[str, int]] = {}
    for var, origin, n in store.con.execute(
        "SELECT variable, origin_id, count(*) FROM sample_origins WHERE dataset_id = ? GROUP BY ALL "
        "ORDER BY variable, origin_id",
        [dataset_id],
    ).fetchall():
        out.setdefault(var, {})[names.get(origin, str(origin))] = int(n)
    return out
