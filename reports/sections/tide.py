"""Tide section: tidal constituents, the predicted tide with its windows, the window table and the
spring-neap ranges (METHODS 15, docs/tides.md; RP-H103 8.3.2.11, 8.6.2.1).

The constituents are the stored fit of ``tide_site`` (default the report's site; ``wxops tide fit``
stores it); the prediction covers ``start`` .. ``end`` (default the ``days`` after the fitted record).
"""

from __future__ import annotations

from functools import partial

import pandas as pd

from wxops.reports.cells import count_text
from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots.tide import tide_prediction_figure
from wxops.reports.sections.context import SectionContext
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.validation import NonNegativeFloat, PositiveFloat, Schema

__all__ = ["SPEC", "build", "constituents_table"]


class TideOptions(Schema):
    """``[tide]`` of REPORT.toml (docs/tides.md)."""

    tide_site: str | None = None
    criterion: str = "water_level >= 2.5"
    duration_h: NonNegativeFloat = 2.0
    start: str | None = None
    end: str | None = None
    days: PositiveFloat = 30.0
    tz: str = "UTC"
    step_min: PositiveFloat = 10.0


SPEC = SectionSpec(name="tide", title="Tides", order=45, options=TideOptions)


def constituents_table(constituents: pd.DataFrame) -> pd.DataFrame:
    """The constituents as the report shows them: amplitude and Greenwich phase with intervals."""
    c = constituents
    return pd.DataFrame(
        {
            "constituent": c["name"],
            "period_h": c["period_h"],
            "amplitude_m": c["amplitude_m"],
            "amplitude_ci_m": c["amplitude_ci_m"],
            "phase_deg": c["phase_deg"],
            "phase_ci_deg": c["phase_ci_deg"],
            "snr": c["snr"],
        }
    )


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The Tides section of a report."""
    from wxops.weather.tide.phase import spring_neap_ranges
    from wxops.weather.tide.predict import prediction_times, tide_frame
    from wxops.weather.tide.store import load_fit
    from wxops.weather.tide.windows import tidal_windows

    site = cfg.get("tide_site") or ctx.site
    fit = load_fit(ctx.store, site)
    first = fit.end if fit.end is not None else pd.Timestamp.now(tz="UTC").normalize()
    start = pd.Timestamp(cfg.get("start")) if cfg.get("start") else first + pd.Timedelta(hours=1)
    end = (
        pd.Timestamp(cfg.get("end"))
        if cfg.get("end")
        else start + pd.Timedelta(days=float(cfg.get("days")))
    )
    times = prediction_times(start, end, float(cfg.get("step_min")))
    pred = tide_frame(fit, times)
    crit = str(cfg.get("criterion"))
    dur = float(cfg.get("duration_h"))
    win = tidal_windows(pred, crit, dur, tz=str(cfg.get("tz")))
    ranges = spring_neap_ranges(fit) if {"M2", "S2"} <= set(fit.constituents["name"]) else None
    measured = None
    if "water_level" in ctx.series and site == ctx.site:
        m = ctx.series["water_level"]
        measured = m[(m.index >= times[0]) & (m.index <= times[-1])]
    s = Section("tide", SPEC.title)
    s.warnings = list(fit.warnings)
    s.text = [
        f"Tidal constituents of {site} (UTide, Rayleigh criterion) from its {fit.variable} record "
        f"{fit.start:%Y-%m-%d %H:%M} to {fit.end:%Y-%m-%d %H:%M} UTC ({fit.span_days:.1f} days, "
        f"{count_text(fit.n, 'value')}) above {fit.datum}, latitude {fit.lat:g}: mean level {fit.mean:.3f} m, "
        f"residual standard deviation {fit.residual_std:.3f} m.",
        f"Tide predicted {times[0]:%Y-%m-%d %H:%M} to {times[-1]:%Y-%m-%d %H:%M} UTC every "
        f"{float(cfg.get('step_min')):g} min from the constituents with SNR >= 2; {len(win)} "
        f"windows with {crit} for at least {dur:g} h (times {cfg.get('tz')}).",
    ]
    if ranges is not None:
        s.text.append(
            f"Mean spring range 2(M2 + S2) = {ranges['spring_range_m']:.3f} m, mean neap range "
            f"2(M2 - S2) = {ranges['neap_range_m']:.3f} m (RP-H103 8.6.2.1: judge tidal "
            f"variations from a period of the same spring-neap phase, `wxops tide phase`)."
        )
    s.tables.append(
        Table(
            "constituents",
            "Tidal constituents",
            constituents_table(fit.constituents),
            note="amplitude [m] and Greenwich phase lag g [deg] with 95 % interval half-widths",
            floatfmt="{:.4g}",
        )
    )
    shown = win.assign(
        start=[t.isoformat(timespec="minutes") for t in win["start"]],
        end=[t.isoformat(timespec="minutes") for t in win["end"]],
    )
    s.tables.append(
        Table(
            "windows",
            f"Tidal windows: {crit} for at least {dur:g} h",
            shown,
            note="start and end are the crossings of the limit; censored: cut by the period's ends",
            floatfmt="{:.3g}",
        )
    )
    s.figures.append(
        FigureItem(
            "prediction",
            "Predicted tide and its windows",
            partial(
                tide_prediction_figure,
                pred,
                win,
                crit,
                f"{site}, fit {fit.fit_id}, {ctx.caption}",
                measured=measured,
                datum=fit.datum,
            ),
        )
    )
    return s
