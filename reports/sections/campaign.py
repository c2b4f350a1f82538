"""Campaign section: per network, P10/P50/P90 duration and waiting on weather by start month."""

from __future__ import annotations

from functools import partial
from typing import Annotated

import numpy as np
import pandas as pd
from pydantic import AfterValidator

from wxops.reports.cells import count_text
from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table, slug
from wxops.reports.plots.campaign import exceedance_figure, gantt_figure, percentiles_figure
from wxops.reports.sections.context import SectionContext
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.choices import SIMULATION_BY as CAMPAIGN_BY
from wxops.weather.errors import WxopsError
from wxops.weather.validation import MAX_HOURS, Schema, between, choice, files

__all__ = ["SPEC", "build", "median_start"]


def _needs(sec, config) -> list[list[str]]:
    out: list[list[str]] = []
    for p in sec.get("networks", []):
        net = config.loaded.get(str(p))
        if net is not None:
            # a limit table's period may be converted from the other one (wxops.operability.limits)
            out += [["tz", "tp"] if v in ("tz", "tp") else [v] for v in sorted(net.variables())]
    return out


def _starts(text: str) -> str:
    """``daily``, ``hourly``, ``step`` or a comma list of dates/times (each an ISO time)."""
    from wxops.weather.choices import START_WORDS
    from wxops.weather.validation import show

    key = text.strip().lower()
    if key in START_WORDS:
        return key
    items = [t.strip() for t in text.split(",")]
    for i, item in enumerate(items):
        try:
            ok = bool(item) and not pd.isna(pd.Timestamp(item))
        except (ValueError, TypeError, OverflowError):
            ok = False
        if not ok:
            what = f"item {i + 1} ({show(item)})" if len(items) > 1 else show(item)
            raise ValueError(
                f"{what} is not one of {', '.join(START_WORDS)} nor a date or time "
                "(a list: 2000-05-01,2001-05-01T06)"
            )
    return text


StartsText = Annotated[str, AfterValidator(_starts)]


def _month_day(text: str) -> str:
    """``MM-DD``, a day of every year (not 02-29)."""
    import re

    m = re.fullmatch(r"(\d{2})-(\d{2})", text.strip())
    ok = False
    if m is not None and (m.group(1), m.group(2)) != ("02", "29"):
        try:
            pd.Timestamp(2001, int(m.group(1)), int(m.group(2)))
            ok = True
        except ValueError:
            pass
    if not ok:
        raise ValueError(f"{text!r} is not a day of the year as MM-DD (e.g. 05-01; not 02-29)")
    return text.strip()


MonthDay = Annotated[str, AfterValidator(_month_day)]


class CampaignOptions(Schema):
    """``[campaign]`` of REPORT.toml (docs/reports.md)."""

    networks: files("network")  # type: ignore[valid-type]
    starts: StartsText = "daily"
    by: choice(CAMPAIGN_BY) = "month"  # type: ignore[valid-type]
    deadline_h: between(0, MAX_HOURS, "h", lo_open=True) | None = None  # type: ignore[valid-type]
    max_gap_h: between(0, MAX_HOURS, "h") = 6.0  # type: ignore[valid-type]
    #: start day of the probabilistic schedule (docs/methods.md 8), MM-DD; default: the middle
    #: of the best start month
    schedule: MonthDay | None = None


SPEC = SectionSpec(
    name="campaign",
    title="Campaign",
    order=50,
    options=CampaignOptions,
    # fleet files ([[vessel]] tables, docs/methods.md 9) load too and are simulated as campaigns
    files={"networks": "wxops.activities.fleet.io:load_network_or_fleet"},
    needs=_needs,
)


_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")


def schedule_day(result, named: str | None) -> tuple[str, str]:
    """The start day (``MM-DD``) of the probabilistic schedule and the reason for it.

    The day the configuration names (``[campaign] schedule``), else the 15th of the best
    start month: the month whose starts have the lowest P50 duration (then P90, then P50
    waiting on weather: :func:`wxops.activities.aggregate.rank_campaign`).
    """
    from wxops.activities.aggregate import rank_campaign

    if named:
        return named, "the day [campaign] schedule names"
    ranked = rank_campaign(result, by="month")
    best = str(ranked.iloc[0]["period"])
    month = _MONTHS.index(best) + 1 if best in _MONTHS else int(best)
    return f"{month:02d}-15", f"the middle of the best start month ({best}, lowest P50 duration)"


def median_start(result) -> pd.Timestamp:
    """The earliest completed start whose duration is nearest the P50 of all completed starts."""
    ok = ~result.censored
    d = result.duration_h[ok]
    p50 = float(np.percentile(d, 50))
    k = int(np.argmin(np.abs(d - p50)))
    return result.start[np.flatnonzero(ok)[k]]


def _section_starts(index: pd.DatetimeIndex, spec: str, step_h: float | None) -> pd.DatetimeIndex:
    """The starts of ``[campaign] starts``; problems named as ``campaign.starts``.

    ``hourly`` on a record whose step is not 1 h is refused (it would start every step, not
    every hour); ``step`` is every step of the record.
    """
    from wxops.activities.starts import select_starts
    from wxops.weather.errors import ConfigError

    if spec == "hourly" and step_h is not None and abs(float(step_h) - 1.0) > 1e-9:
        raise ConfigError(
            f"campaign.starts: 'hourly' asks for a start every hour, but the record's step is "
            f'{float(step_h):g} h: give starts = "step" (a start at every {float(step_h):g} h step) '
            'or "daily"'
        )
    try:
        return select_starts(index, "hourly" if spec == "step" else spec)
    except WxopsError as exc:
        raise type(exc)(f"campaign.starts: {str(exc).removeprefix('--starts: ')}") from None


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The campaign section (RP-H103 8.5.3, docs/methods.md 6): networks simulated from every start."""
    from wxops.activities.aggregate import exceedance, rank_campaign, summarise
    from wxops.activities.simulate import simulate

    df = ctx.series
    by = cfg.get("by", "month")
    deadline = cfg.get("deadline_h")
    max_gap = float(cfg.get("max_gap_h", 6.0))
    starts = _section_starts(
        pd.DatetimeIndex(df.index), cfg.get("starts", "daily"), ctx.info.get("step_h")
    )
    s = Section("campaign", "Campaign")
    s.text.append(
        f"Each network is simulated against the record from every start ({cfg.get('starts', 'daily')}: "
        f"{count_text(len(starts), 'start')}) with the discrete rules of docs/methods.md 6: continuous activities wait for "
        "a window of their T_R, interruptible ones work whenever the limits hold. Starts that cannot "
        "finish inside the record, or whose weather-dependent activities meet a data gap longer than "
        f"{max_gap:g} h (unknown weather, not bad weather), are censored and left out of the statistics."
    )
    from wxops.activities.fleet.model import Fleet

    fleets = []
    for path in cfg.get("networks", []):
        net = ctx.extra["loaded"][str(path)]
        if isinstance(net, Fleet):  # fleet files: after the networks (wxops.reports.plots.fleet)
            fleets.append(net)
            continue
        # each network keeps its own deadline_h (docs/methods.md 8), else the section's
        deadline = net.deadline_h if net.deadline_h is not None else cfg.get("deadline_h")
        res = simulate(df, net, starts=starts, max_gap_h=max_gap)
        summ = summarise(res, by=by, deadline_h=deadline)
        overall = summarise(res, by="all", deadline_h=deadline)
        table = pd.concat([summ, overall], ignore_index=True)
        name = net.name
        s.tables.append(
            Table(
                f"{name}_by_{by}",
                f"{name}: duration and waiting on weather by start {by} [h]",
                table,
                floatfmt="{:.0f}",
                formats={"p_deadline": "{:.3f}"},
                note=f"{count_text(res.n_starts, 'start')}, {res.n_censored} censored ({res.n_censored_by('end')} end of "
                f"record, {res.n_censored_by('gap')} unfilled data gap, docs/methods.md 6); planned duration without "
                f"weather {res.base_h:g} h; n = completed starts; WoW = duration - planned."
                + (f" p_deadline: share finishing within {deadline:g} h." if deadline else "")
                + (" " + " ".join(res.notes) if res.notes else ""),
            )
        )
        if by in ("month", "week"):
            ranked = rank_campaign(res, by=by)
            s.tables.append(
                Table(
                    f"{name}_ranking",
                    f"{name}: start {by}s ranked (as wxops campaign prints them)",
                    ranked,
                    floatfmt="{:.0f}",
                    formats={"p_deadline": "{:.3f}"},
                    note="best first: by P50, then P90 duration, then P50 waiting on weather [h]; "
                    "n = completed starts; censored starts counted by reason.",
                )
            )
            best = ranked.iloc[0]
            s.results.setdefault("best_start", []).append(
                {
                    "network": name,
                    "period": best["period"],
                    "p50_h": float(best["p50_h"]),
                    "p90_h": float(best["p90_h"]),
                    "by": by,
                    "anchor": f"tab-campaign-{slug(name + '_ranking')}",
                }
            )
        s.figures.append(
            FigureItem(
                f"{name}_percentiles",
                f"{name}: P10/P50/P90 by start {by}",
                partial(percentiles_figure, summ, name, ctx.caption),
            )
        )
        curves = pd.concat([exceedance(res, by="all"), exceedance(res, by=by)], ignore_index=True)
        s.tables.append(
            Table(
                f"{name}_exceedance",
                f"{name}: exceedance of the duration",
                curves,
                floatfmt="{:.3g}",
                export_only=True,
                note="duration_h at the 0-100 % quantiles (5 % steps); "
                "p_exceed = P(D > duration_h).",
            )
        )
        s.figures.append(
            FigureItem(
                f"{name}_exceedance",
                f"{name}: exceedance of the duration",
                partial(exceedance_figure, curves, name, ctx.caption),
            )
        )
        t_med = median_start(res)
        one = simulate(
            df, net, starts=pd.DatetimeIndex([t_med]), max_gap_h=max_gap, per_activity=True
        )
        acts = one.per_activity().drop_duplicates("activity", keep="last")  # last attempts
        planned = net.critical_path().table
        s.tables.append(
            Table(
                f"{name}_median_start",
                f"{name}: activities of the median-case start "
                f"{t_med:%Y-%m-%d %H:%M} UTC ({one.duration_h[0]:g} h)",
                acts[["activity", "activity_start", "activity_end"]],
                export_only=len(acts) > 40,
            )
        )
        s.figures.append(
            FigureItem(
                f"{name}_gantt",
                f"{name}: Gantt chart of the median-case start",
                partial(
                    gantt_figure,
                    acts,
                    planned,
                    t_med,
                    name,
                    ctx.caption,
                    title_note=f"{t_med:%Y-%m-%d} ({one.duration_h[0] / 24:.1f} days)",
                ),
            )
        )
        try:
            fig, tab = schedule_items(ctx, cfg, net, *schedule_day(res, cfg.get("schedule")))
        except WxopsError as exc:
            # no year holds that day, or every such start is censored: said, not left out silently
            s.text.append(f"{name}: no probabilistic schedule: {exc}.".replace("..", "."))
        else:
            s.figures.append(fig)
            s.tables.append(tab)
    if fleets:
        from wxops.reports.plots.fleet import campaign_items

        tables, figures = campaign_items(
            df, fleets, starts, by=by, max_gap_h=max_gap, caption=ctx.caption
        )
        s.tables += tables
        s.figures += figures
    return s


def schedule_items(ctx: SectionContext, cfg: SectionConfig, net, day: str, why: str):
    """The probabilistic Gantt chart (docs/methods.md 8) and its table for starts on ``day``
    (``MM-DD``, one per record year); ``why`` says how the day was chosen (:func:`schedule_day`)."""
    from wxops.activities.aggregate import schedule
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import schedule_starts, start_time_of_day
    from wxops.reports.plots.gantt import probabilistic_gantt

    st = schedule_starts(pd.DatetimeIndex(ctx.series.index), day)
    # a buoy reporting at :50 starts at 00:50, the record's first step of the day (methods 8)
    minutes = int(start_time_of_day(st).total_seconds() // 60)
    clock = f"{minutes // 60:02d}:{minutes % 60:02d} UTC" + (
        ", the record's first step after 00:00" if minutes else ""
    )
    res = simulate(
        ctx.series, net, starts=st, max_gap_h=float(cfg.get("max_gap_h", 6.0)), per_activity=True
    )
    table = pd.DataFrame(schedule(res, day))
    fig = FigureItem(
        f"{net.name}_schedule",
        f"{net.name}: probabilistic schedule of a start on {day}",
        partial(
            probabilistic_gantt,
            table,
            net.name,
            ctx.caption,
            title_note=f"(start {day}, {count_text((~res.censored).sum(), 'record year')})",
        ),
        note=f"start day {day}: {why}",
    )
    tab = Table(
        f"{net.name}_schedule",
        f"{net.name}: P10/P50/P90 start and end per activity, start on {day} [h]",
        table[
            [
                "activity",
                "start_p10_h",
                "start_p50_h",
                "start_p90_h",
                "end_p10_h",
                "end_p50_h",
                "end_p90_h",
            ]
        ],
        floatfmt="{:.0f}",
        export_only=len(table) > 40,
        note=f"one start per record year at {day} {clock}, {why}; uncensored starts only "
        f"({res.n_censored} censored); after restarts, the last attempt.",
    )
    return fig, tab
