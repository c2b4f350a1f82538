"""Decision verification: replay archived forecasts against what happened (docs/methods.md 11; RP-H103 8.4, 8.6.4).

For every archived issue the planned start is the operation's ``start_at``
rule after the issue (else the first forecast step at or after the issue: a fixed
``planned_start`` is one time and is not replayed, which :attr:`Verification.start_rule`
says); its lead time (planned start minus issue time [h]) is in the per-issue table
(``lead_h``). The decision is the go/no-go rule of :mod:`wxops.activities.gonogo` (the same
windows, the same bracketing of window ends, the alpha rule on the ensemble
mean, ``p_exceed`` over members; the forecast's age is not an issue here).
The truth is ``safe`` when every true value of every limited parameter in the
closed window ``[t, t + T_R]`` (each checked activity at its offset) stays
below ``OP_LIM`` (a minimum limit: at or above it). The truth gets the short-gap
fill of docs/methods.md 1.3 first (gaps up to ``max_gap_h`` interpolated,
:mod:`wxops.weather.gaps`), as everywhere; an issue whose windows the filled truth
still does not cover completely at its native step is counted in ``n_no_truth``
and left out.

A rule that needs members (``ensemble``, ``both``, or a ``p_accept`` sweep) on an
archive without members (deterministic) is an error, not a fall-back to alpha.

Counts: ``go_safe`` (correct GO), ``go_exceed`` (GO into an exceedance: the
risk), ``nogo_safe`` (NO-GO on a safe window: lost opportunity, ``T_R`` hours
each), ``nogo_exceed`` (correct NO-GO). Rates: ``exceed_rate = go_exceed /
(go_safe + go_exceed)``, ``lost_rate = nogo_safe / (go_safe + nogo_safe)``
(None when the denominator is 0). The trade-off curve repeats the count over a
grid of alpha (one alpha for every maximum limit, ``OP_WF = alpha x OP_LIM``)
or of ``p_accept``.

Everything is vectorised over issues and members: window bounds by
``searchsorted`` on a (group, lead) key, sums by cumulative sums.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.gonogo.evaluate import NS_PER_H, eval_limit, missing_parameters
from wxops.activities.gonogo.model import Operation, next_start_at
from wxops.activities.record import step_h_of
from wxops.weather.errors import ConfigError, DataError
from wxops.weather.gaps import DIRECTIONS, fill_short_gaps, max_gap_steps
from wxops.weather.timeaxis import iso_utc

__all__ = [
    "DEFAULT_ALPHA_GRID",
    "DEFAULT_P_GRID",
    "Verification",
    "fill_truth",
    "planned_starts",
    "start_rule_text",
    "verify",
]

DEFAULT_ALPHA_GRID = tuple(np.round(np.arange(0.5, 1.0001, 0.05), 2))
DEFAULT_P_GRID = tuple(np.round(np.arange(0.0, 1.0001, 0.05), 2))
_K = 1.0e6  # hours between groups on the (group, lead) search key: far beyond any horizon


@dataclass
class Verification:
    """Contingency table, rates and trade-off curve of one operation's decisions over an archive."""

    operation: str
    rule: str
    t_r_h: float
    n_issues: int
    n_no_truth: int
    go_safe: int
    go_exceed: int
    nogo_safe: int
    nogo_exceed: int
    lost_opportunity_h: float
    exceed_rate: float | None
    lost_rate: float | None
    swept: str
    curve: pd.DataFrame = field(repr=False)
    issues: pd.DataFrame = field(repr=False)
    forecast_dataset: str | None = None
    start_rule: str = ""
    max_gap_h: float = 6.0
    truth_filled_steps: int = 0

    def lead_summary(self) -> dict[str, float | None]:
        """Lead time of the decisions with truth, planned start minus issue [h]: min, median, max."""
        lead = self.issues.loc[self.issues["truth"] != "none", "lead_h"].to_numpy(float)
        if not lead.size:
            return {"min": None, "median": None, "max": None}
        return {
            "min": float(lead.min()),
            "median": float(np.median(lead)),
            "max": float(lead.max()),
        }

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (the issue's keys); ``issues`` (per issue) is left out."""
        d: dict[str, Any] = {"forecast_dataset": self.forecast_dataset}
        d |= {
            k: getattr(self, k)
            for k in (
                "operation",
                "rule",
                "t_r_h",
                "n_issues",
                "n_no_truth",
                "go_safe",
                "go_exceed",
                "nogo_safe",
                "nogo_exceed",
                "lost_opportunity_h",
                "exceed_rate",
                "lost_rate",
                "swept",
                "start_rule",
                "max_gap_h",
                "truth_filled_steps",
            )
        }
        d["lead_h"] = self.lead_summary()
        d["curve"] = [
            {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in r.items()}
            for r in self.curve.to_dict(orient="records")
        ]
        return d

    def table(self) -> pd.DataFrame:
        """The 2 x 2 contingency table (rows: decision; columns: what happened)."""
        return pd.DataFrame(
            {
                "safe": [self.go_safe, self.nogo_safe],
                "exceeded": [self.go_exceed, self.nogo_exceed],
            },
            index=pd.Index(["GO", "NO-GO"], name="decision"),
        )


def start_rule_text(op: Operation) -> str:
    """How :func:`planned_starts` chose each issue's planned start, in words (with the lead it implies)."""
    if op.start_at is not None:
        return f"start_at {op.start_at} {op.tz}: the next such time after each issue"
    text = "the first forecast step of each issue (lead 0 h where the forecast starts at its issue)"
    if op.planned_start is not None:
        text += (
            f"; the operation's planned_start {iso_utc(op.planned_start)} is one time and is "
            "not replayed (use start_at for a daily start)"
        )
    return text


def fill_truth(
    truth: pd.DataFrame, columns: list[str], max_gap_h: float
) -> tuple[pd.DataFrame, int]:
    """The truth with its short gaps filled (docs/methods.md 1.3) in ``columns``, and the number
    of values filled. ``truth`` is on its native regular step (``attrs["step_h"]`` or inferred)."""
    if len(truth) < 3:
        return truth, 0
    steps = max_gap_steps(max_gap_h, step_h_of(truth))
    out = truth.copy()
    filled = 0
    for c in columns:
        if c in out.columns:
            x, n = fill_short_gaps(out[c].to_numpy(float), steps, circular=c in DIRECTIONS)
            out[c] = x
            filled += n
    return out, filled


def planned_starts(
    op: Operation, issued: pd.DatetimeIndex, first_step: pd.DatetimeIndex
) -> pd.DatetimeIndex:
    """Planned start per issue: the ``start_at`` rule after the issue, else its first forecast step."""
    if op.start_at is not None:
        return next_start_at(issued, op.start_at, op.tz)
    return first_step


def _windows(
    key: np.ndarray,
    group_lo: np.ndarray,
    group_hi: np.ndarray,
    t_first: np.ndarray,
    t_last: np.ndarray,
    g: np.ndarray,
    a_h: np.ndarray,
    b_h: np.ndarray,
):
    """Row bounds ``[lo, hi)`` per group of the values covering ``[a, b]`` (hours after the group's issue),
    with the bracketing values outside the window (as :func:`wxops.activities.gonogo.evaluate.window_bounds`), and coverage."""
    lo = np.searchsorted(key, g * _K + a_h, side="right") - 1
    hi = np.searchsorted(key, g * _K + b_h, side="left") + 1
    lo = np.clip(lo, group_lo, group_hi - 1)
    hi = np.clip(hi, group_lo + 1, group_hi)
    covered = (a_h >= t_first - 1e-9) & (b_h <= t_last + 1e-9)
    return lo, hi, covered


def _groups(codes: np.ndarray, lead_h: np.ndarray):
    """Per group (rows sorted by group, lead): first row, end row, first and last lead [h]; the search key."""
    n = int(codes.max()) + 1 if codes.size else 0
    starts = np.searchsorted(codes, np.arange(n), side="left")
    ends = np.searchsorted(codes, np.arange(n), side="right")
    return starts, ends, lead_h[starts], lead_h[ends - 1], codes * _K + lead_h


def _reach_rows(
    op: Operation, frame: pd.DataFrame, lead_h: np.ndarray, alpha: float | None, use_op_lim: bool
) -> list[tuple[Any, np.ndarray]]:
    """Per checked step: rows that break the rule (``x >= OP_WF``, or ``x >= OP_LIM`` with ``use_op_lim``)."""
    out = []
    for step in op.steps:
        if not step.checked:
            continue
        bad = np.zeros(len(frame), bool)
        for lim in step.limits:
            e = eval_limit(step, lim, frame, lead_h)
            with np.errstate(invalid="ignore"):
                if lim.bound == "min":
                    bad |= e.bad
                elif use_op_lim:
                    bad |= ~(e.x < e.op_lim)
                elif alpha is not None:
                    bad |= ~(e.x < alpha * e.op_lim)
                else:
                    bad |= e.bad
        out.append((step, bad))
    return out


def _window_any(bad: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    cs = np.concatenate([[0], np.cumsum(bad)])
    return cs[hi] - cs[lo] > 0


def verify(
    op: Operation,
    archive: pd.DataFrame,
    truth: pd.DataFrame,
    *,
    rule: str | None = None,
    alpha_grid: tuple[float, ...] | None = None,
    p_grid: tuple[float, ...] | None = None,
    p_accept: float | None = None,
    max_gap_h: float = 6.0,
    dataset: str | None = None,
) -> Verification:
    """Replay every issue of ``archive`` against ``truth`` (module docstring).

    Parameters
    ----------
    archive : long table of forecasts as :meth:`wxops.weather.store.Store.forecast_archive` returns it:
        ``issued``, ``time`` (UTC), optional ``member``, canonical variables.
    truth : measured/hindcast series on its native regular step (``Store.series``), UTC index.
    rule : ``alpha``, ``ensemble`` or ``both`` (default: the operation's; ``alpha`` without a p_accept).
    p_accept : the acceptable probability (default: the operation's).
    alpha_grid, p_grid : the swept values of the trade-off curve (the first one given is swept;
        default: p_accept 0..1 by 0.05 for the ensemble rule, else alpha 0.5..1 by 0.05).
    max_gap_h : the truth's gaps up to this length are filled (docs/methods.md 1.3) [h].
    dataset : the forecast dataset's name, recorded in the result.

    Raises
    ------
    DataError : an empty archive, a limited parameter it lacks, or a rule that needs members
        on an archive without them.
    """
    if op.unrestricted_steps():
        raise ConfigError(
            f"operation {op.name!r} is weather-unrestricted under {op.standard.describe()}: "
            "a forecast rule does not apply, there is nothing to verify"
        )
    if archive.empty:
        raise DataError("the forecast archive is empty")
    p_acc = p_accept if p_accept is not None else op.p_accept
    rule = rule or ("alpha" if p_acc is None else op.rule)
    if rule not in ("alpha", "ensemble", "both"):
        raise ConfigError(f"rule {rule!r}: one of alpha, ensemble, both")
    if rule != "alpha" and p_acc is None and p_grid is None:
        raise ConfigError(f"rule {rule!r} needs p_accept (in the operation file or --p-accept)")
    lacking = missing_parameters(op, archive)
    if lacking:
        raise DataError(f"the forecast archive lacks limited parameter(s): {', '.join(lacking)}")
    cols_in = [c for c in archive.columns if c not in ("issued", "time", "member", "lead_h")]
    iss_ns = pd.DatetimeIndex(archive["issued"]).as_unit("ns").asi8
    tim_ns = pd.DatetimeIndex(archive["time"]).as_unit("ns").asi8
    mem = (
        archive["member"].fillna(-1).to_numpy(np.int64)
        if "member" in archive.columns
        else np.full(len(archive), -1, np.int64)
    )
    order = np.lexsort(
        (tim_ns, mem, iss_ns)
    )  # by issue, member, time (the store's order: a no-op pass)
    if not (np.diff(order) == 1).all():
        iss_ns, tim_ns, mem = iss_ns[order], tim_ns[order], mem[order]
        arch = archive.iloc[order].reset_index(drop=True)
    else:
        arch = archive.reset_index(drop=True)
    if (rule != "alpha" or p_grid is not None) and (mem < 0).any():
        n_det = len(np.unique(iss_ns[mem < 0]))
        raise DataError(
            f"operation {op.name!r}: rule {rule!r}"
            + (" with a p_accept sweep" if rule == "alpha" else "")
            + " needs ensemble members (p_exceed), but "
            + (f"forecast {dataset!r}" if dataset else "the forecast archive")
            + f" has {n_det} deterministic issue(s) without members: verify an ensemble, or "
            "--rule alpha (no quiet fall-back to the alpha rule)"
        )
    new_issue = np.concatenate([[True], iss_ns[1:] != iss_ns[:-1]])
    icode = np.cumsum(new_issue) - 1
    issues = pd.DatetimeIndex(pd.to_datetime(iss_ns[new_issue], utc=True))
    a_lead = (tim_ns - iss_ns) / NS_PER_H
    new_pair = new_issue | np.concatenate([[True], mem[1:] != mem[:-1]])
    pcode = np.cumsum(new_pair) - 1
    p_issue = icode[new_pair]
    n_mem = np.bincount(p_issue, minlength=issues.size)
    # first forecast step of each issue (rows of an issue's first member are sorted by time)
    first_step = pd.to_datetime(np.minimum.reduceat(tim_ns, np.flatnonzero(new_issue)), utc=True)
    starts = planned_starts(op, issues, pd.DatetimeIndex(first_step))
    start_h = (starts.as_unit("ns").asi8 - issues.as_unit("ns").asi8) / NS_PER_H
    params = [c for c in op.parameters() if c in arch.columns]
    others = [c for c in ("tp", "tz", "tm01", "wave_dir") if c in arch.columns and c not in params]
    cols = [c for c in params + others if c in cols_in]

    # ensemble mean per (issue, valid time): missing in any member -> missing (as the go/no-go does)
    lead_min = np.rint(a_lead * 60).astype(
        np.int64
    )  # minutes of lead (an analysis step may be < 0)
    lead0 = int(lead_min.min())
    mkey = icode * np.int64(1 << 24) + (lead_min - lead0)
    ukey, inv = np.unique(mkey, return_inverse=True)
    size = np.bincount(inv, minlength=ukey.size)
    mean_cols = {}
    for c in cols:
        x = arch[c].to_numpy(float)
        ok = np.isfinite(x)
        tot = np.bincount(inv, weights=np.where(ok, x, 0.0), minlength=ukey.size)
        cnt = np.bincount(inv, weights=ok, minlength=ukey.size)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean_cols[c] = np.where(cnt == size, tot / np.maximum(cnt, 1), np.nan)
    m_code = ukey >> 24
    m_lead = ((ukey & ((1 << 24) - 1)) + lead0) / 60.0
    mean = pd.DataFrame(mean_cols)
    m_groups = _groups(m_code, m_lead)
    p_groups = _groups(pcode, a_lead)

    truth, n_filled = fill_truth(truth.sort_index(), list(truth.columns), max_gap_h)
    t_ns = pd.DatetimeIndex(truth.index).as_unit("ns").asi8
    t_present = np.ones(len(truth), bool)
    for c in params:
        t_present &= np.isfinite(truth[c].to_numpy(float)) if c in truth.columns else False
    t_reach = (
        _reach_rows(op, truth, np.zeros(len(truth)), None, use_op_lim=True) if len(truth) else []
    )

    def alpha_go(alpha: float | None) -> np.ndarray:
        go = np.ones(issues.size, bool)
        lo_g, hi_g, f_g, l_g, key = m_groups
        for step, bad in _reach_rows(op, mean, m_lead, alpha, use_op_lim=False):
            a = start_h + step.offset_h
            lo, hi, cov = _windows(
                key, lo_g, hi_g, f_g, l_g, np.arange(issues.size), a, a + step.t_r_h
            )
            go &= cov & ~_window_any(bad, lo, hi)
        return go

    n_pairs = int(pcode[-1]) + 1
    reach = np.zeros(n_pairs, bool)
    lo_g, hi_g, f_g, l_g, key = p_groups
    for step, bad in _reach_rows(op, arch, a_lead, None, use_op_lim=True):
        a = start_h[p_issue] + step.offset_h
        lo, hi, cov = _windows(key, lo_g, hi_g, f_g, l_g, np.arange(n_pairs), a, a + step.t_r_h)
        reach |= ~cov | _window_any(bad, lo, hi)
    p_exceed = np.bincount(p_issue, weights=reach, minlength=issues.size) / n_mem

    has_truth = np.ones(issues.size, bool)
    safe = np.ones(issues.size, bool)
    s_ns = starts.as_unit("ns").asi8
    cs_present = np.concatenate([[0], np.cumsum(t_present)])
    for step, bad in t_reach:
        a = s_ns + np.int64(round(step.offset_h * NS_PER_H))
        b = a + np.int64(round(step.t_r_h * NS_PER_H))
        lo = np.searchsorted(t_ns, a, side="left")
        hi = np.searchsorted(t_ns, b, side="right")
        n_in = hi - lo
        ok = (
            (n_in > 0)
            & (a >= t_ns[0])
            & (b <= t_ns[-1])
            & (cs_present[hi] - cs_present[lo] == n_in)
        )
        has_truth &= ok
        safe &= ~_window_any(bad, lo, hi)
    if not t_reach:
        has_truth[:] = False

    def counts(go: np.ndarray) -> dict[str, Any]:
        h = has_truth
        gs, ge = int((go & safe & h).sum()), int((go & ~safe & h).sum())
        ns, ne = int((~go & safe & h).sum()), int((~go & ~safe & h).sum())
        return {
            "go_safe": gs,
            "go_exceed": ge,
            "nogo_safe": ns,
            "nogo_exceed": ne,
            "exceed_rate": ge / (gs + ge) if gs + ge else None,
            "lost_rate": ns / (gs + ns) if gs + ns else None,
        }

    def decision(a_go: np.ndarray, pa: float | None, r: str) -> np.ndarray:
        if r == "alpha" or pa is None:
            return a_go
        e_go = p_exceed <= pa
        return e_go if r == "ensemble" else a_go & e_go

    base_alpha = alpha_go(None)
    go = decision(base_alpha, p_acc, rule)
    head = counts(go)
    if alpha_grid is None and p_grid is None:
        if rule == "alpha":
            alpha_grid = DEFAULT_ALPHA_GRID
        else:
            p_grid = DEFAULT_P_GRID
    rows = []
    if alpha_grid is not None:
        swept = "alpha"
        for a in alpha_grid:
            rows.append({"alpha": float(a)} | counts(decision(alpha_go(float(a)), p_acc, rule)))
    else:
        swept = "p_accept"
        for pa in p_grid or DEFAULT_P_GRID:  # never empty here: filled above when neither is given
            rows.append(
                {"p_accept": float(pa)}
                | counts(decision(base_alpha, float(pa), "ensemble" if rule == "alpha" else rule))
            )
    per_issue = pd.DataFrame(
        {
            "issued": issues,
            "start": starts,
            "lead_h": start_h,
            "members": n_mem,
            "alpha_go": base_alpha,
            "p_exceed": p_exceed,
            "go": go,
            "truth": np.where(~has_truth, "none", np.where(safe, "safe", "exceeded")),
        }
    )
    return Verification(
        operation=op.name,
        rule=rule,
        t_r_h=op.t_r_h,
        n_issues=int(has_truth.sum()),
        n_no_truth=int((~has_truth).sum()),
        lost_opportunity_h=head["nogo_safe"] * op.t_r_h,
        swept=swept,
        curve=pd.DataFrame(rows),
        issues=per_issue,
        forecast_dataset=dataset,
        start_rule=start_rule_text(op),
        max_gap_h=float(max_gap_h),
        truth_filled_steps=n_filled,
        **{
            k: head[k]
            for k in (
                "go_safe",
                "go_exceed",
                "nogo_safe",
                "nogo_exceed",
                "exceed_rate",
                "lost_rate",
            )
        },
    )


def describe(v: Verification) -> str:
    """One line: counts, rates and the lead time of the decisions, for a report or a log."""

    def pct(x):
        return "n/a" if x is None else f"{100 * x:.1f} %"

    lead = v.lead_summary()
    if lead["min"] is None:
        lead_text = "no decision with truth"
    elif lead["min"] == lead["max"]:
        lead_text = f"lead time {lead['min']:g} h"
    else:
        lead_text = f"lead time {lead['min']:g} .. {lead['max']:g} h (median {lead['median']:g} h)"
    return (
        f"{v.n_issues} issues with truth ({v.n_no_truth} without): GO {v.go_safe} safe / {v.go_exceed} into an "
        f"exceedance ({pct(v.exceed_rate)}); NO-GO {v.nogo_safe} on safe windows ({pct(v.lost_rate)}, "
        f"{v.lost_opportunity_h:g} h lost) / {v.nogo_exceed} correct; {lead_text}"
    )
