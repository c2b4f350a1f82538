"""Archived forecasts as decision forecasts (docs/methods.md 13 (a)).

The archive of a site (``Store.forecast_archive``: every issue's values, long by issue,
member and valid time) is put on the record's grid: an issue counts from the first
record step at or after its issue time (so "issued at or before ``s``" holds), its
values are interpolated linearly in time onto the record's steps between the
forecast's own valid times (never extrapolated), and it covers the leads up to its
last valid time. A candidate step no issue covers is censored ``no_forecast``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from wxops.activities.decide.forecasts import ForecastSet
from wxops.weather.errors import ConfigError, DataError

__all__ = ["ArchiveForecasts", "archive_set"]


def archive_set(
    archive: pd.DataFrame,
    record_index: pd.DatetimeIndex,
    step_h: float,
    variables: list[str],
    horizon: int | None = None,
    name: str = "archive",
) -> ForecastSet:
    """A :class:`ForecastSet` on the record's grid from a long archive table.

    ``archive``: columns ``issued``, ``member`` (NaN/None for a deterministic forecast),
    ``time`` and the variables. Issues with different member counts are refused.
    """
    if archive.empty:
        raise DataError(f"forecast dataset {name!r} holds no values")
    t0 = record_index[0].value
    dt_ns = int(round(step_h * 3.6e12))
    a = archive.copy()
    a["member"] = a["member"].fillna(-1).astype(int) if "member" in a else -1
    iss_ns = pd.DatetimeIndex(a["issued"]).as_unit("ns").asi8
    val_ns = pd.DatetimeIndex(a["time"]).as_unit("ns").asi8
    a["i_step"] = -((t0 - iss_ns) // dt_ns)  # ceil((issued - t0) / dt)
    a["t_frac"] = (val_ns - t0) / dt_ns
    issues_t = np.sort(a["issued"].unique())
    members = sorted(a["member"].unique())
    m_count = a.groupby("issued")["member"].nunique()
    if m_count.nunique() > 1:
        raise DataError(
            f"forecast dataset {name!r}: issues with different numbers of members "
            f"({', '.join(str(x) for x in sorted(m_count.unique()))})"
        )
    n_m = len(members)
    issue_steps = -((t0 - pd.DatetimeIndex(issues_t).as_unit("ns").asi8) // dt_ns)
    last = a.groupby("issued")["t_frac"].max().reindex(issues_t).to_numpy()
    cover = (
        np.floor(last + 1e-9).astype(np.int64) + 1 - issue_steps
    )  # leads up to the last valid step
    cover = np.maximum(cover, 0)
    h = int(cover.max()) if horizon is None else int(horizon)
    cover = np.minimum(cover, h)
    shape = (n_m, issue_steps.size, h)
    vals = {v: np.full(shape, np.nan) for v in variables}
    leads = np.arange(h)
    for (iss, mem), g in a.groupby(["issued", "member"], sort=True):  # one issue at a time
        j = int(np.searchsorted(issues_t, np.datetime64(iss)))
        m = members.index(mem)
        tx = g["t_frac"].to_numpy(dtype=float)
        order = np.argsort(tx)
        tgt = issue_steps[j] + leads
        inside = (tgt >= tx[order][0] - 1e-9) & (tgt <= tx[order][-1] + 1e-9)
        for v in variables:
            if v not in g:
                continue
            y = g[v].to_numpy(dtype=float)[order]
            vals[v][m, j] = np.where(inside, np.interp(tgt, tx[order], y), np.nan)
    if n_m == 1:
        vals = {v: x[0] for v, x in vals.items()}
    return ForecastSet(name, issue_steps.astype(np.int64), h, cover, vals, 0 if n_m == 1 else n_m)


@dataclass
class ArchiveForecasts:
    """The archived forecasts of one dataset, the same in every realisation."""

    name: str
    archive: pd.DataFrame
    issue_every_h: float = 0.0

    @classmethod
    def from_store(cls, store, site: str, dataset: str) -> ArchiveForecasts:
        """The site's forecast dataset ``dataset``.

        Raises
        ------
        ConfigError : the site has no forecast dataset of that name (the names it has).
        """
        issues = store.forecast_issues(site)
        have = sorted(issues["dataset"].unique()) if not issues.empty else []
        if dataset not in have:
            raise ConfigError(
                f"--decide-on {dataset!r}: site {site!r} has no forecast dataset of that name "
                f"(it has: {', '.join(have) or 'none'}; or use --decide-on synthetic)"
            )
        arch = store.forecast_archive(site, dataset=dataset)
        gaps = (
            issues[issues["dataset"] == dataset]["issued"].sort_values().diff().dt.total_seconds()
        )
        every = float(np.nanmedian(gaps) / 3600.0) if len(gaps) > 1 else 0.0
        return cls(dataset, arch, every)

    def describe(self) -> str:
        n = self.archive["issued"].nunique()
        return f"archived forecasts {self.name!r} ({n} issues)"

    def realise(self, frame, step_h, k, horizon, lead_steps) -> ForecastSet:
        cols = [c for c in frame.columns if c in self.archive.columns]
        fs = archive_set(self.archive, frame.index, step_h, cols, None, self.name)
        for c in frame.columns:  # what the archive lacks (e.g. a direction) is not forecast
            if c not in fs.values:
                fs.values[c] = np.full(fs.shape, np.nan)
        return fs
