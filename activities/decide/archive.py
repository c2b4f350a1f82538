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
    t0 = pd.Timestamp(record_index[0]).as_unit("ns").value
    dt_ns = int(round(step_h * 3.6e12))
    mem = archive["member"] if "member" in archive else pd.Series(-1, index=archive.index)
    mem_codes, members = pd.factorize(mem.fillna(-1).astype(int), sort=True)
    iss_ns = pd.DatetimeIndex(archive["issued"]).as_unit("ns").asi8
    iss_codes, iss_unique = pd.factorize(iss_ns, sort=True)
    per_issue = pd.Series(mem_codes).groupby(iss_codes).nunique()
    if per_issue.nunique() > 1:
        raise DataError(
            f"forecast dataset {name!r}: issues with different numbers of members "
            f"({', '.join(str(x) for x in sorted(per_issue.unique()))})"
        )
    n_m, n_i = len(members), len(iss_unique)
    # an issue counts from the first record step at or after its issue time
    issue_steps = -((t0 - np.asarray(iss_unique, dtype=np.int64)) // dt_ns)
    tf = (pd.DatetimeIndex(archive["time"]).as_unit("ns").asi8 - t0) / dt_ns
    last = pd.Series(tf).groupby(iss_codes).max().to_numpy()
    cover = np.maximum(np.floor(last + 1e-9).astype(np.int64) + 1 - issue_steps, 0)
    h = int(cover.max()) if horizon is None else int(horizon)
    cover = np.minimum(cover, h)
    # every (issue, member) series on the record's steps by linear interpolation in time,
    # all at once: one sorted key per row (group, time), a searchsorted per target step
    g = iss_codes.astype(np.int64) * n_m + mem_codes
    tmin = float(min(tf.min(), issue_steps.min()))
    span = float(max(tf.max(), issue_steps.max() + h) - tmin) + 10.0
    order = np.lexsort((tf, g))
    g, tf_s = g[order], tf[order]
    key = g * span + (tf_s - tmin)
    gt = (np.arange(n_i)[:, None] * n_m + np.arange(n_m)[None, :]).T[:, :, None]  # (m, i, 1)
    tt = (issue_steps[None, :, None] + np.arange(h)[None, None, :]).astype(float)
    kt = (gt * span + (tt - tmin)).ravel()
    gt_f = np.broadcast_to(gt, (n_m, n_i, h)).ravel()
    r = np.clip(np.searchsorted(key, kt - 1e-6, side="left"), 0, key.size - 1)
    lft = np.clip(r - 1, 0, key.size - 1)
    exact = (g[r] == gt_f) & (np.abs(key[r] - kt) < 1e-6)
    between = ~exact & (g[r] == gt_f) & (g[lft] == gt_f) & (r > 0)
    t_t = tt.ravel() if n_m == 1 else np.broadcast_to(tt, (n_m, n_i, h)).ravel()
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(between, (t_t - tf_s[lft]) / (tf_s[r] - tf_s[lft]), 0.0)
    vals = {}
    for v in variables:
        if v not in archive:
            continue
        y = archive[v].to_numpy(dtype=float)[order]
        out = np.where(exact, y[r], np.where(between, y[lft] + w * (y[r] - y[lft]), np.nan))
        vals[v] = out.reshape(n_m, n_i, h)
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
