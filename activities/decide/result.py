"""The result of a campaign decided on forecasts and its summaries (docs/methods.md 13 Output).

Per (realisation, start): duration and waiting with decisions, the censoring reason,
exceedances, aborts and lost-opportunity hours; beside them the perfect-foresight
simulation of the same starts. Per start period (:meth:`DecideResult.summary`):
P10/P50/P90 over starts and realisations of the decided duration, the perfect
foresight's over the same starts, the paired differences (pairs uncensored in
both), the probability of at least one exceedance per start, mean exceedances,
aborts and lost-opportunity hours.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.aggregate import period_labels
from wxops.activities.decide.kernel import DecisionRule
from wxops.activities.simulate_result import SimulationResult

__all__ = ["DecideResult", "DECIDE_REASONS", "REASON_CODES"]

#: censoring reasons with decisions, in increasing precedence (``gap`` wins)
DECIDE_REASONS = ("end", "no_forecast", "restarts", "gap")
#: ``reason_code`` values: 0 completed, then :data:`DECIDE_REASONS` in order
REASON_CODES = ("", *DECIDE_REASONS)


def _pct(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) if x.size else float("nan")


def _mean(x: np.ndarray) -> float:
    return float(x.mean()) if x.size else float("nan")


@dataclass
class DecideResult:
    """Per (realisation, start) outcome of :func:`wxops.activities.decide.decide`.

    Attributes
    ----------
    network : network name.
    forecast : which forecasts (dataset, or the synthetic model and its parameters).
    rule : the decision rule.
    alpha : the alpha factor or table name (``""`` for the ensemble rule).
    step_h : record step [h].
    start : the starts (UTC), ``n_s`` of them.
    duration_h, wow_h : ``(R, n_s)`` with decisions [h], NaN when censored.
    reason_code : ``(R, n_s)`` censoring reason as a code into :data:`REASON_CODES`
        (``""``, ``end``, ``no_forecast``, ``restarts``, ``gap``); :attr:`reason` decodes it.
    n_exceed, n_abort : ``(R, n_s)`` exceedances and aborts per start.
    lost_h : ``(R, n_s)`` lost-opportunity hours (NO-GO on a truly workable window) [h].
    perfect : the perfect-foresight simulation of the same starts.
    """

    network: str
    forecast: str
    rule: DecisionRule
    alpha: str
    step_h: float
    start: pd.DatetimeIndex
    duration_h: np.ndarray
    wow_h: np.ndarray
    reason_code: np.ndarray
    n_exceed: np.ndarray
    n_abort: np.ndarray
    lost_h: np.ndarray
    perfect: SimulationResult
    notes: list[str] = field(default_factory=list)

    @property
    def reason(self) -> np.ndarray:
        """``(R, n_s)`` censoring reasons as text (``""`` for a completed start)."""
        return np.asarray(REASON_CODES, dtype=object)[self.reason_code].astype(str)

    @property
    def ok(self) -> np.ndarray:
        """``(R, n_s)``: the (realisation, start) pair completed."""
        return self.reason_code == 0

    @property
    def realisations(self) -> int:
        return int(self.duration_h.shape[0])

    @property
    def n_starts(self) -> int:
        return len(self.start)

    def censored_counts(self) -> dict[str, int]:
        """Censored (realisation, start) pairs by reason (``n_censored_<reason>``)."""
        out = {"n_censored": int((self.reason_code != 0).sum())}
        out.update(
            {
                f"n_censored_{r}": int((self.reason_code == k + 1).sum())
                for k, r in enumerate(DECIDE_REASONS)
            }
        )
        return out

    def per_start(self) -> pd.DataFrame:
        """One row per (start, realisation): ``start``, ``realisation``, ``duration_h``,
        ``duration_h_perfect``, ``wow_h``, ``n_exceed``, ``n_abort``, ``lost_opportunity_h``,
        ``censored`` and ``censored_perfect`` (the reasons, empty when completed)."""
        r, n_s = self.duration_h.shape
        return pd.DataFrame(
            {
                "start": np.tile(self.start, r),
                "realisation": np.repeat(np.arange(r), n_s),
                "duration_h": self.duration_h.ravel(),
                "duration_h_perfect": np.tile(self.perfect.duration_h, r),
                "wow_h": self.wow_h.ravel(),
                "n_exceed": self.n_exceed.ravel(),
                "n_abort": self.n_abort.ravel(),
                "lost_opportunity_h": self.lost_h.ravel(),
                "censored": self.reason.ravel(),
                "censored_perfect": np.tile(np.asarray(self.perfect.reason), r),
            }
        )

    def per_start_summary(self) -> pd.DataFrame:
        """One row per start: the probability of at least one exceedance over realisations,
        mean exceedances, aborts, lost hours and the decided P50 beside the perfect duration."""
        ok = self.ok
        with np.errstate(invalid="ignore"):
            nr = ok.sum(axis=0)
            p_ex = np.where(
                nr > 0, ((self.n_exceed > 0) & ok).sum(axis=0) / np.maximum(nr, 1), np.nan
            )
        return pd.DataFrame(
            {
                "start": self.start,
                "n_realisations": nr,
                "p_exceed_start": p_ex,
                "n_exceed_mean": _masked_mean(self.n_exceed, ok),
                "n_abort_mean": _masked_mean(self.n_abort, ok),
                "lost_opportunity_h_mean": _masked_mean(self.lost_h, ok),
                "duration_p50_h": _masked_pct(self.duration_h, ok, 50),
                "duration_h_perfect": self.perfect.duration_h,
            }
        )

    def summary(self, *, by: str = "month") -> pd.DataFrame:
        """One row per start period (docs/methods.md 13 Output); the statistics of the decided
        runs are over the uncensored (realisation, start) pairs of the period."""
        keys, labels = period_labels(self.start, by)
        ok = self.ok
        pok = np.asarray(self.perfect.reason) == ""
        pd_h = self.perfect.duration_h
        rows = []
        for k in np.unique(keys):
            sel = keys == k
            okp = ok[:, sel]
            d = self.duration_h[:, sel][okp]
            w = self.wow_h[:, sel][okp]
            dp = pd_h[sel & pok]
            pair = okp & pok[sel][None, :]
            diff = (self.duration_h[:, sel] - pd_h[sel][None, :])[pair]
            n_ex = self.n_exceed[:, sel][okp]
            rows.append(
                {
                    "period": labels[k],
                    "n_starts": int(sel.sum()),
                    "n_realisations": self.realisations,
                    "n": int(d.size),
                    "n_censored": int((~okp).sum()),
                    **{
                        f"n_censored_{r}": int((self.reason_code[:, sel] == c + 1).sum())
                        for c, r in enumerate(DECIDE_REASONS)
                    },
                    "mean_h": _mean(d),
                    "p10_h": _pct(d, 10),
                    "p50_h": _pct(d, 50),
                    "p90_h": _pct(d, 90),
                    "wow_p50_h": _pct(w, 50),
                    "wow_p90_h": _pct(w, 90),
                    "n_perfect": int(dp.size),
                    "p10_h_perfect": _pct(dp, 10),
                    "p50_h_perfect": _pct(dp, 50),
                    "p90_h_perfect": _pct(dp, 90),
                    "n_paired": int(diff.size),
                    "d_p10_h": _pct(diff, 10),
                    "d_p50_h": _pct(diff, 50),
                    "d_p90_h": _pct(diff, 90),
                    "p_exceed_start": _mean((n_ex > 0).astype(float)),
                    "n_exceed_mean": _mean(n_ex.astype(float)),
                    "n_abort_mean": _mean(self.n_abort[:, sel][okp].astype(float)),
                    "lost_opportunity_h_mean": _mean(self.lost_h[:, sel][okp]),
                }
            )
        return pd.DataFrame(rows)

    def summary_dict(self, *, by: str = "month", site: str | None = None) -> dict[str, Any]:
        """The JSON object of ``wxops simulate --decide-on``."""
        return {
            "network": self.network,
            "site": site,
            "method": "decided on forecasts",
            "forecast": self.forecast,
            "rule": self.rule.rule,
            "alpha": self.alpha or None,
            "p_accept": self.rule.p_accept if self.rule.rule != "alpha" else None,
            "on_exceed": self.rule.on_exceed,
            "abort_delay_h": self.rule.abort_delay_h,
            "decision_lead_h": self.rule.decision_lead_h,
            "step_h": self.step_h,
            "realisations": self.realisations,
            "n_starts": self.n_starts,
            **self.censored_counts(),
            "n_censored_perfect": self.perfect.n_censored,
            "by": by,
            "by_period": self.summary(by=by).to_dict(orient="records"),
            "notes": list(self.notes),
        }


def _masked_mean(x: np.ndarray, ok: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        s = np.where(ok, x, 0).sum(axis=0).astype(float)
        c = ok.sum(axis=0)
        return np.where(c > 0, s / np.maximum(c, 1), np.nan)


def _masked_pct(x: np.ndarray, ok: np.ndarray, q: float) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.nanpercentile(np.where(ok, x, np.nan), q, axis=0)
