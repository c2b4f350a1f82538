"""Persistence section: calm statistics per threshold, calm histograms, window map, waiting times."""

from __future__ import annotations

from functools import partial
from typing import Annotated

import pandas as pd
from pydantic import AfterValidator, Field

from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table, slug
from wxops.reports.plots.persistence import (
    calm_weibull_figure,
    threshold_figure,
    window_heatmap_figure,
)
from wxops.reports.sections.context import SectionContext, captured_warnings
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.analyses import MAX_GAP, PERSISTENCE, WINDOWS
from wxops.weather.validation import MAX_ITEMS, Schema, param_type

#: the options' types are the declared parameters' (wxops.weather.analyses): the bounds, units
#: and words of `wxops persistence` / `wxops windows` and of Site.persistence / Site.windows
_HS = param_type(PERSISTENCE.param("hs"))
_DURATIONS = param_type(WINDOWS.param("durations_h"))
_MAX_GAP = param_type(MAX_GAP)
_MODE = param_type(PERSISTENCE.param("mode"))
_WEIBULL = param_type(PERSISTENCE.param("weibull"))

__all__ = [
    "SPEC",
    "PersistenceOptions",
    "build",
    "calm_durations",
    "monthly_table",
    "persistence_display",
    "waiting_table",
    "waiting_wide",
]


def _criterion(text: str) -> str:
    """A criterion that parses and names known variables (the parser's message otherwise)."""
    from wxops.weather.criteria import parse_criterion
    from wxops.weather.errors import WxopsError

    try:
        parse_criterion(text)
    except WxopsError as exc:
        raise ValueError(str(exc)) from None
    return text


CriterionText = Annotated[str, AfterValidator(_criterion)]


class PersistenceOptions(Schema):
    """``[persistence]`` of REPORT.toml (docs/reports.md)."""

    thresholds_hs_m: _HS = [1.0, 1.5, 2.0, 2.5, 3.0]  # type: ignore[valid-type]
    criteria: Annotated[list[CriterionText], Field(max_length=MAX_ITEMS)] = []
    durations_h: _DURATIONS = [6, 12, 24, 48, 72]  # type: ignore[valid-type]
    detail: Annotated[list[CriterionText], Field(max_length=MAX_ITEMS)] | None = None
    max_gap_h: _MAX_GAP = MAX_GAP.default  # type: ignore[valid-type]
    mode: _MODE = "samples"  # type: ignore[valid-type]
    weibull: _WEIBULL = "mle"  # type: ignore[valid-type]

    @classmethod
    def cross_check(cls, values: dict) -> list[tuple[str, str]]:
        """Checks across options, run on every table (see ``SectionSpec``)."""
        if values.get("thresholds_hs_m") == [] and not values.get("criteria"):
            return [("", "give thresholds_hs_m or criteria")]
        return []


def _needs(sec, config) -> list[list[str]]:
    from wxops.weather.criteria import parse_criterion
    from wxops.weather.errors import WxopsError

    needs = [["hs"]] if sec.get("thresholds_hs_m") else []
    for c in sec.get("criteria", []):
        try:
            needs += [[v] for v in parse_criterion(c).variables]
        except WxopsError:
            pass  # reported by the config check with the parser's message
    return needs


SPEC = SectionSpec(
    name="persistence",
    title="Persistence and weather windows",
    order=40,
    options=PersistenceOptions,
    needs=_needs,
)


def persistence_display(p: pd.DataFrame) -> pd.DataFrame:
    """The calm-statistics columns of the tidy persistence table (:func:`~wxops.weather.persistence.tidy`).

    The columns are :data:`~wxops.weather.persistence_columns.REPORT_COLUMNS`; the calm Weibull
    fit is read from the ``wc_*`` columns the CLI's table and CSV show.
    """
    from wxops.weather.persistence import tidy
    from wxops.weather.persistence_columns import REPORT_COLUMNS

    out = tidy(p)
    return out[[c for c in REPORT_COLUMNS if c in out.columns]].reset_index(drop=True)


def monthly_table(p: pd.DataFrame) -> pd.DataFrame:
    """Per month: Nc, tau_c, tau_s, p_calm (and the censored calms) from a ``by="month"`` table."""
    cols = {
        "period": "month",
        "Nc": "Nc",
        "censored_calm": "censored_calm",
        "tau_c_h": "tau_c_h",
        "tau_s_h": "tau_s_h",
        "p_calm": "p_calm",
    }
    return p[list(cols)].rename(columns=cols).set_index("month")


def ks_table(p: pd.DataFrame) -> pd.DataFrame:
    """Per criterion: the calm-duration Weibull fit, its KS statistic and 5 % critical value.

    The ``wc_*`` columns of the tidy persistence table (``wc_ks_critical`` = 1.36/sqrt(n),
    ``n`` the durations fitted: the complete calms ``Nc`` unless ``weibull = "censored"``).
    """
    from wxops.weather.persistence import tidy

    t = tidy(p)
    t = t[t["wc_scale_h"].notna()]
    crit = t["wc_ks_critical"].astype(float)
    # the durations fitted: complete calms, and the censored ones too for the censored MLE
    n = t["Nc"] + t["censored_calm"].where(t["wc_method"] == "censored", 0)
    return pd.DataFrame(
        {
            "criterion": t["criterion"],
            "n": n.astype(int),
            "wc_scale_h": t["wc_scale_h"].astype(float),
            "wc_shape": t["wc_shape"].astype(float),
            "ks_D": t["wc_ks"].astype(float),
            "ks_crit_5pct": crit,
            "ks_passes": t["wc_supported"].astype(bool),
        }
    ).reset_index(drop=True)


def waiting_table(w: pd.DataFrame) -> pd.DataFrame:
    """Waiting time for a window per period and length: the main columns of ``wxops windows``.

    :data:`wxops.weather.windows.MAIN_COLUMNS` (but the criterion, the table's title) under
    the CLI table's headers (``censored_waits``).
    """
    from wxops.weather.windows import HEADERS, MAIN_COLUMNS

    cols = [c for c in MAIN_COLUMNS if c in w.columns and c not in ("criterion", "note")]
    return w[cols].rename(columns=HEADERS).reset_index(drop=True)


def waiting_wide(w: pd.DataFrame) -> pd.DataFrame:
    """Waits per month (rows) with mean/P50/P90 per window length (columns) [h]."""
    periods = list(dict.fromkeys(w["period"]))
    out = pd.DataFrame(index=pd.Index(periods, name="period"))
    for d, g in w.groupby("duration_h", sort=True):
        g = g.set_index("period").reindex(periods)
        for col, lab in (("wait_mean_h", "mean"), ("wait_p50_h", "P50"), ("wait_p90_h", "P90")):
            out[f"{d:g}h {lab}"] = g[col].to_numpy()
    out.columns = [f"wait {c} [h]" for c in out.columns]
    return out


def calm_durations(df: pd.DataFrame, criterion: str, *, max_gap_h: float, mode: str):
    """Durations of the complete calm events [h] and the censored-calm count (docs/methods.md 1)."""
    from wxops.weather.events import detect_events, prepare

    prep = prepare(df, criterion, max_gap_h=max_gap_h, mode=mode)
    ev = detect_events(prep)
    calm = ev.calm
    return ev.duration_h[calm & ~ev.censored], int((calm & ev.censored).sum()), prep.dt_h


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The persistence section (RP-H103 8.5.2, docs/methods.md 1-3 and 2.5)."""
    from wxops.weather.persistence import fit_of, persistence_table, tidy
    from wxops.weather.windows import window_table

    df = ctx.series
    mode, max_gap, weibull = (
        cfg.get("mode", "samples"),
        float(cfg.get("max_gap_h", 6.0)),
        cfg.get("weibull", "mle"),
    )
    thresholds = [float(x) for x in cfg.get("thresholds_hs_m", [])]
    sweep = [f"hs < {x:g}" for x in thresholds]
    extra = list(cfg.get("criteria", []))
    s = Section("persistence", "Persistence and weather windows")
    with captured_warnings() as cw:
        p = tidy(  # the columns of `wxops persistence --format csv`
            persistence_table(
                df, sweep + extra, by="all", mode=mode, max_gap_h=max_gap, weibull=weibull
            )
        )
    s.warnings = cw.messages
    s.text.append(
        f"Calm = the criterion holds; durations in {mode} mode, gaps up to {max_gap:g} h filled "
        "(docs/methods.md 1.3); events touching the record's ends or an unfilled gap are censored: "
        "counted, not in the means. tau_c = Tc / Nc (RP-H103 8.5.2.3); Weibull fit of the "
        f"complete calm durations by {weibull}; tau_c_fhs = Ttot F / Nc and the Graham form "
        "A (-ln F)^(-1/beta) of 8.5.2.4."
    )
    s.tables.append(
        Table(
            "calm_statistics",
            "Calm and storm statistics per criterion (whole record)",
            persistence_display(p),
            floatfmt="{:.3g}",
            note="durations [h]; wc_scale_h (tc), wc_shape (beta), wc_ks: Weibull fit of "
            "the calm durations (the wc_* columns of wxops persistence); "
            "p_calm = fraction of known steps where the criterion holds; "
            "P10-P90: spread of the per-year tau_c.",
        )
    )
    if len(sweep) >= 2:
        t = p.iloc[: len(sweep)].copy()
        t["threshold"] = thresholds
        s.figures.append(
            FigureItem(
                "tau_c_nc",
                "tau_c and Nc against the Hs threshold",
                partial(threshold_figure, t, "Hs", ctx.caption),
            )
        )
    detail = cfg.get("detail") or (extra[:1] or sweep[len(sweep) // 2 : len(sweep) // 2 + 1])
    durations = cfg.get("durations_h", [6, 12, 24, 48, 72])
    for crit in detail:
        row = p[p["criterion"] == crit]
        if row.empty:
            with captured_warnings():
                row = tidy(
                    persistence_table(
                        df, crit, by="all", mode=mode, max_gap_h=max_gap, weibull=weibull
                    )
                )
        d, n_cens, _ = calm_durations(df, crit, max_gap_h=max_gap, mode=mode)
        fit = fit_of(row.iloc[0], "calm")
        s.figures.append(
            FigureItem(
                f"calm_weibull_{crit}",
                f"Calm durations on Weibull paper, {crit}",
                partial(calm_weibull_figure, d, fit, n_cens, crit, ctx.caption),
            )
        )
        with captured_warnings():
            pm = persistence_table(
                df, crit, by="month", mode=mode, max_gap_h=max_gap, weibull=weibull
            )
        s.tables.append(
            Table(
                f"monthly_{crit}",
                f"Calm statistics per month, {crit}",
                monthly_table(pm),
                floatfmt="{:.3g}",
                formats={"p_calm": "{:.3f}"},
                note="Nc: complete calm periods (censored ones apart); tau_c, tau_s: "
                "mean calm and storm durations [h] (RP-H103 8.5.2.3); p_calm: "
                "fraction of known steps where the criterion holds.",
            )
        )
        w = window_table(df, crit, durations, by="month", max_gap_h=max_gap)
        if 24 in [float(x) for x in durations]:
            w24 = w[(w["duration_h"] == 24) & (w["period"] != "all")].dropna(subset=["wait_p90_h"])
            if len(w24):
                worst, best = (
                    w24.iloc[int(w24["wait_p90_h"].to_numpy().argmax())],
                    w24.iloc[int(w24["wait_p90_h"].to_numpy().argmin())],
                )
                s.results.setdefault("wait_24h", []).append(
                    {
                        "criterion": crit,
                        "worst_month": worst["period"],
                        "worst_p90_h": worst["wait_p90_h"],
                        "best_month": best["period"],
                        "best_p90_h": best["wait_p90_h"],
                        "anchor": f"tab-persistence-{slug('waiting_' + crit)}",
                    }
                )
        s.figures.append(
            FigureItem(
                f"windows_{crit}",
                f"Window probability by month, {crit}",
                partial(window_heatmap_figure, w, crit, ctx.caption),
            )
        )
        pw = w.pivot(index="period", columns="duration_h", values="p_window")
        pw = pw.reindex(list(dict.fromkeys(w["period"])))
        pw.columns = [f"p_window_{c:g}h" for c in pw.columns]
        s.tables.append(
            Table(
                f"p_window_{crit}",
                f"Window probability by month, {crit}",
                pw,
                floatfmt="{:.3f}",
                note="fraction of the month's start steps at which a window of "
                "that length begins (docs/methods.md 2.5).",
            )
        )
        s.tables.append(
            Table(
                f"waiting_{crit}",
                f"Waiting time for a window [h], {crit}",
                waiting_wide(w),
                floatfmt="{:.0f}",
                note="mean / P50 / P90 of the wait from each step of the month to "
                "the start of the next window of that length [h] (docs/methods.md 2.5).",
            )
        )
        s.tables.append(
            Table(
                f"waiting_long_{crit}",
                f"Waiting time for a window, {crit}",
                waiting_table(w),
                floatfmt="{:.3g}",
                export_only=True,
                note="waits [h] from each step to the start of the next window; "
                "censored = waits running past the data, not averaged.",
            )
        )
    s.tables.insert(
        1,
        Table(
            "weibull_ks",
            "Weibull fit of the calm durations: KS test",
            ks_table(p),
            floatfmt="{:.3g}",
            note="ks_D: Kolmogorov-Smirnov distance between the fitted Weibull and "
            "the complete calm durations; ks_crit_5pct = 1.36/sqrt(n), the "
            "5 % critical value (large-sample, parameters fitted: conservative).",
        ),
    )
    return s
