"""The ``tide`` group: harmonic analysis, prediction, pairing, tidal windows, spring-neap phase (docs/tides.md)."""

from __future__ import annotations

from typing import Any

import click

from wxops.context import AppContext, pass_app
from wxops.output import emit, format_option
from wxops.params import MAX_HOURS, Float, Time
from wxops.weather.choices import TIDE_VARIABLES

__all__ = ["tide", "COMMANDS"]

_step_option = click.option(
    "--step-min",
    type=Float(1, 1440, unit="min"),
    default=None,
    help="Time step of the predicted series [min] [default: 60 for predict, 10 for windows].",
)


def _iso(t: Any) -> str:
    return t.isoformat(timespec="seconds")


@click.group()
def tide() -> None:
    """Water levels and tides: fit constituents (UTide), predict, tidal windows, lunar phase.

    \b
    Examples:
      wxops ingest coops_9454460_hourly_height_2005-09.csv --site cg --kind measured --lat 61.0233 --lon -147.085
      wxops tide fit cg --datum 'station datum'
      wxops tide predict cg --start 2005-10-04 --end 2005-11-03
      wxops tide windows cg --criterion 'water_level >= 2.5' --duration-h 2 --start 2005-10-04 --end 2005-11-03
      wxops tide phase cg --date 2005-10-15
      wxops tide pair field --tide-site cg --dataset field+tide
    """


@tide.command("fit")
@click.argument("site")
@click.option(
    "--variable",
    type=click.Choice(TIDE_VARIABLES),
    default="water_level",
    show_default=True,
    help="The record to analyse.",
)
@click.option("--dataset", default=None, help="Dataset name within the site.")
@click.option("--kind", default=None, help="Dataset kind (measured, hindcast).")
@click.option(
    "--datum",
    default=None,
    help="Datum of the levels (MLLW, LAT, MSL, station datum) [default: what the file states].",
)
@click.option(
    "--lat", type=Float(-90, 90, unit="deg"), default=None, help="Gauge latitude [default: site's]."
)
@click.option("--start", type=Time(), default=None, help="First time to fit (UTC).")
@click.option("--end", type=Time(), default=None, help="Last time to fit (UTC).")
@click.option("--no-save", is_flag=True, help="Fit and print only: store nothing.")
@format_option
@pass_app
def fit(
    app: AppContext,
    site: str,
    variable: str,
    dataset: str | None,
    kind: str | None,
    datum: str | None,
    lat: float | None,
    start: str | None,
    end: str | None,
    no_save: bool,
    fmt: str,
) -> None:
    """Fit tidal constituents (UTide, Rayleigh criterion) and store them with the residual surge.

    \b
    Examples:
      wxops tide fit cg
      wxops tide fit cg --datum MLLW --format json
      wxops tide fit cg --start 2005-09-01 --end 2005-09-30 --no-save

    Amplitudes [m] and Greenwich phase lags g [deg] with their 95 % intervals (``±``); SNR is the
    signal-to-noise ratio (a prediction sums the constituents with SNR >= 2). For a water level the
    tide and the residual surge are stored beside the measured level.
    """
    from wxops.weather.tide.store import fit_site

    store = app.store(read_only=no_save)
    f = fit_site(
        store,
        site,
        variable=variable,
        dataset=dataset,
        kind=kind,
        datum=datum,
        lat=lat,
        start=start,
        end=end,
        save=not no_save,
    )
    for w in f.warnings:
        click.echo(f"warning: {w}", err=True)
    c = f.constituents.drop(columns=["lind"])
    if fmt == "json":
        emit(
            {
                "record": f.record(),
                "residual_std_m": f.residual_std,
                "constituents": c,
                "warnings": f.warnings,
            },
            fmt,
        )
        return
    title = (
        f"site {site}  {f.variable} above {f.datum}  {_iso(f.start)} .. {_iso(f.end)} "
        f"({f.span_days:.1f} days, {f.n} values)  lat {f.lat:g}\n"
        f"mean {f.mean:.4f} m  residual std {f.residual_std:.4f} m  {len(c)} constituents "
        f"(Rayleigh criterion, UTide {f.utide_version})"
        + ("" if no_save else f"  stored as fit {f.fit_id}")
    )
    if fmt == "table":
        c = c.rename(columns={"amplitude_ci_m": "±m", "phase_ci_deg": "±deg"})
    emit(c, fmt, title=title)


@tide.command("predict")
@click.argument("site")
@click.option("--start", type=Time(), required=True, help="First time (UTC, past or future).")
@click.option("--end", type=Time(), required=True, help="Last time (UTC).")
@_step_option
@click.option(
    "--dataset",
    "store_as",
    default=None,
    help="Store the prediction as this dataset of the site (tide and water_level) instead of "
    "printing it.",
)
@format_option
@pass_app
def predict(
    app: AppContext,
    site: str,
    start: str,
    end: str,
    step_min: float | None,
    store_as: str | None,
    fmt: str,
) -> None:
    """Predict the tide for any period from the site's stored constituents.

    \b
    Examples:
      wxops tide predict cg --start 2005-10-04 --end 2005-10-05
      wxops tide predict cg --start 2030-01-01 --end 2030-12-31 --dataset tide2030
      wxops tide predict cg --start 2005-10-04 --end 2005-10-05 --step-min 10 --format csv
    """
    from wxops.weather.tide.predict import tide_frame
    from wxops.weather.tide.store import load_fit, store_prediction

    store = app.store(read_only=store_as is None)
    f = load_fit(store, site)
    times = _times(start, end, step_min or 60.0)
    if store_as is not None:
        new_id = store_prediction(store, f, times, name=store_as)
        emit(
            {
                "site": site,
                "dataset": store_as,
                "dataset_id": new_id,
                "fit_id": f.fit_id,
                "steps": len(times),
                "start": times[0],
                "end": times[-1],
            },
            fmt,
        )
        return
    df = tide_frame(f, times)[["tide"]]
    emit(
        df,
        fmt,
        title=f"site {site}: tide [m above {f.datum}] predicted from fit {f.fit_id} "
        f"({len(f.used())} constituents with SNR >= 2)",
    )


def _times(start: str, end: str, step_min: float) -> Any:
    from wxops.weather.errors import InputError
    from wxops.weather.tide.predict import prediction_times

    times = prediction_times(start, end, step_min)
    if len(times) == 0:
        raise InputError(f"--start {start} is after --end {end}")
    if len(times) > 50_000_000:
        raise InputError(f"{len(times)} time steps: choose a shorter period or a longer --step-min")
    return times


@tide.command("windows")
@click.argument("site")
@click.option(
    "--criterion",
    required=True,
    help="Level criterion on the predicted tide, e.g. 'water_level >= 2.5' or 'tide <= 1'.",
)
@click.option(
    "--duration-h",
    type=Float(0, MAX_HOURS, unit="h"),
    required=True,
    help="Shortest window [h].",
)
@click.option("--start", type=Time(), required=True, help="First time (UTC).")
@click.option("--end", type=Time(), required=True, help="Last time (UTC).")
@click.option(
    "--tz", default="UTC", show_default=True, help="Time zone of the table (Europe/Oslo, -08:00)."
)
@_step_option
@format_option
@pass_app
def windows(
    app: AppContext,
    site: str,
    criterion: str,
    duration_h: float,
    start: str,
    end: str,
    tz: str,
    step_min: float | None,
    fmt: str,
) -> None:
    """Tidal windows per day: when the predicted level meets the criterion for the duration.

    \b
    Examples:
      wxops tide windows cg --criterion 'water_level >= 2.5' --duration-h 2 --start 2005-10-04 --end 2005-11-03
      wxops tide windows cg --criterion 'water_level >= 2.5' --duration-h 3 --start 2005-10-04 --end 2005-10-10 --tz America/Anchorage --format json

    Start and end are the crossings of the limit (interpolated between steps); ``censored``: cut
    by the start or end of the period. peak_m: highest level in the window.
    """
    from wxops.weather.tide.predict import tide_frame
    from wxops.weather.tide.store import load_fit
    from wxops.weather.tide.windows import tidal_windows

    f = load_fit(app.store(read_only=True), site)
    times = _times(start, end, step_min or 10.0)
    w = tidal_windows(tide_frame(f, times), criterion, duration_h, tz=tz)
    out = w.assign(start=[_iso(t) for t in w["start"]], end=[_iso(t) for t in w["end"]])
    days = len(set(times.tz_convert(w.attrs["tz"]).strftime("%Y-%m-%d")))
    emit(
        out,
        fmt,
        title=f"site {site}: {len(w)} windows with {criterion} for >= {duration_h:g} h on "
        f"{out['date'].nunique()} of {days} days (tide predicted from fit {f.fit_id}, "
        f"datum {f.datum}, times {tz})",
    )


@tide.command("phase")
@click.argument("site")
@click.option("--date", "when", type=Time(), required=True, help="The planned date or time (UTC).")
@click.option("--start", type=Time(), default=None, help="Record to search from [default: fit's].")
@click.option("--end", type=Time(), default=None, help="Record to search to [default: fit's].")
@click.option(
    "--window-d",
    type=Float(0, 7.38, lo_open=True, unit="d"),
    default=1.0,
    show_default=True,
    help="Same phase: within this many days of the cycle.",
)
@format_option
@pass_app
def phase(
    app: AppContext,
    site: str,
    when: str,
    start: str | None,
    end: str | None,
    window_d: float,
    fmt: str,
) -> None:
    """Spring-neap phase of a date (M2-S2 beat, 14.77 d), the record's periods of the same phase,
    spring and neap ranges (RP-H103 8.6.2.1).

    \b
    Examples:
      wxops tide phase cg --date 2005-10-15
      wxops tide phase cg --date 2030-06-01 --start 2005-09-01 --end 2005-10-03 --format json
    """
    from wxops.weather.tide.phase import phase_of, same_phase_periods, spring_neap_ranges
    from wxops.weather.tide.store import load_fit

    f = load_fit(app.store(read_only=True), site)
    p = phase_of(f, when)
    ranges = spring_neap_ranges(f)
    periods = same_phase_periods(f, when, start=start, end=end, window_d=window_d)
    if fmt == "json":
        emit({**p, **ranges, "fit_id": f.fit_id, "periods": periods}, fmt)
        return
    title = (
        f"site {site} {_iso(p['time'])}: phase {p['phase']:.3f} of the {p['cycle_d']:.2f}-day "
        f"spring-neap cycle ({p['state']}; {p['days_since_spring']:.1f} d after spring, spring in "
        f"{p['days_to_spring']:.1f} d, neap in {p['days_to_neap']:.1f} d); range that day "
        f"{p['range_m']:.2f} m\nmean spring range {ranges['spring_range_m']:.3f} m, mean neap "
        f"range {ranges['neap_range_m']:.3f} m (± {ranges['range_ci_m']:.3f}); periods of the "
        f"record with the same phase (± {window_d:g} d):"
    )
    emit(periods, fmt, title=title)


@tide.command("pair")
@click.argument("site")
@click.option("--tide-site", required=True, help="The site whose stored fit predicts the tide.")
@click.option("--dataset", "name", required=True, help="Name of the new dataset at SITE.")
@click.option("--waves", default=None, help="The wave dataset at SITE [default: its one dataset].")
@format_option
@pass_app
def pair(
    app: AppContext, site: str, tide_site: str, name: str, waves: str | None, fmt: str
) -> None:
    """Store SITE's waves with a water level: measured, else predicted tide plus the record's surge, else tide.

    \b
    Examples:
      wxops tide pair field --tide-site cg --dataset field+tide
      wxops simulate field --dataset field+tide --network pullin.toml

    The new dataset lies on the wave dataset's times; simulations, windows and persistence take
    it with --dataset NAME and criteria such as 'hs < 1.5 and water_level >= 2.5'.
    """
    from wxops.weather.tide.store import pair_tide

    r = pair_tide(app.store(), tide_site, onto=site, name=name, waves=waves)
    for w in r.warnings:
        click.echo(f"warning: {w}", err=True)
    out = r.as_dict()
    if fmt != "json":  # the warnings went to stderr; the variables as one cell
        del out["warnings"]
        out["variables"] = " ".join(out["variables"])
    emit(out, fmt)


COMMANDS: list[click.Command] = [tide]
