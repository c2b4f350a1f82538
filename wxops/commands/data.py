"""Store commands: ``ingest``, ``sites``, ``info``, ``export``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from wxops.context import AppContext, pass_app
from wxops.options import param_options, spec_options, spec_params
from wxops.output import FORMATS, emit, format_option
from wxops.params import OutputFile
from wxops.weather.analyses import SPLICE
from wxops.weather.analysis import Param
from wxops.weather.choices import KINDS, ON_CONFLICT
from wxops.weather.errors import InputError
from wxops.weather.readers import input_formats

__all__ = ["COMMANDS", "parse_mapping"]


def parse_mapping(items: tuple[str, ...]) -> dict[str, str]:
    """``("hs=WVHT", "tp=DPD")`` -> ``{"hs": "WVHT", "tp": "DPD"}`` (also comma-separated)."""
    from wxops.weather.readers.common import EXTRA_KEYS
    from wxops.weather.variables import VARIABLES

    allowed = (*VARIABLES, *EXTRA_KEYS)
    out: dict[str, str] = {}
    for item in items:
        for part in filter(None, (p.strip() for p in item.split(","))):
            if "=" not in part:
                raise click.BadParameter(f"{part!r}: expected canonical=column", param_hint="--map")
            key, col = (x.strip() for x in part.split("=", 1))
            if key not in allowed:
                raise click.BadParameter(
                    f"{key!r} is not a canonical variable ({', '.join(allowed)})",
                    param_hint="--map",
                )
            out[key] = col
    return out


def _output_format(ctx: click.Context, param: click.Parameter, value: str) -> str:
    """``--format`` is the output format everywhere; an input format given to it is refused by name."""
    if value in FORMATS:
        return value
    if value in input_formats():
        raise click.BadParameter(
            f"{value!r} is an input format: use --input-format {value} "
            f"(--format is the output format: {', '.join(FORMATS)})"
        )
    raise click.BadParameter(f"{value!r} is not one of {', '.join(FORMATS)}")


#: ``--dataset`` of ``info`` and ``export``
_DATASET = Param("dataset", "text", "Dataset name.")

#: ``ingest``'s options before ``--format``, declared once (names are ``ingest_files``' keywords)
INGEST_PARAMS = (
    Param("site", "text", "Site name (created on first use).", required=True),
    Param(
        "fmt_in",
        "choice",
        "Input format (auto: detected from the file).",
        default="auto",
        choices=tuple(input_formats()),
        flag="--input-format",
        show_default=True,
    ),
    Param(
        "kind", "choice", "What the data are.", default="hindcast", choices=KINDS, show_default=True
    ),
    Param(
        "dataset",
        "text",
        "Dataset name within the site [default: the kind]; "
        "files of one dataset merge into one series.",
    ),
    Param("provider", "text", "Who produced the data (e.g. 'ECMWF ERA5', 'NDBC')."),
    Param("issued", "time", "Forecast issue time (ISO 8601; UTC unless an offset is given)."),
    Param(
        "lat",
        "float",
        "Site latitude [deg N]; for a NetCDF grid: the point to take.",
        lo=-90,
        hi=90,
        unit="deg",
    ),
    Param("lon", "float", "Site longitude [deg E].", lo=-180, hi=360, unit="deg"),
    Param(
        "max_distance_km",
        "float",
        "Grids: farthest sea point from --lat/--lon [km] [default: one cell's diagonal].",
        lo=0,
        hi=20_040,
        lo_open=True,
        unit="km",
    ),
    Param(
        "depth_m",
        "float",
        "Water depth [m].",
        lo=0,
        hi=12_000,
        lo_open=True,
        unit="m",
        flag="--depth",
    ),
    Param("notes", "text", "Free-text notes on the site (replace the stored ones)."),
    Param("all_points", "flag", "NetCDF grid: every sea point as its own site SITE_latX_lonY."),
    Param(
        "mapping",
        "texts",
        "Map a column to a canonical variable, e.g. --map hs=Hm0 (repeatable).",
        flag="--map",
        metavar="CANONICAL=COLUMN",
    ),
    Param("time_format", "text", "strftime format of the time column, e.g. %Y-%m-%d-%H."),
    Param("tz", "text", "Time zone of times without an offset, e.g. Europe/Oslo [default: UTC]."),
    Param(
        "on_conflict",
        "choice",
        "Different values for a time already stored: fail, take the new, keep the old.",
        default="error",
        choices=ON_CONFLICT,
        show_default=True,
    ),
)


@click.command()
@click.argument("files", nargs=-1, required=True, type=click.Path(path_type=Path))
@param_options(INGEST_PARAMS)
@click.option(
    "--format",
    "--report",
    "fmt",
    default="table",
    show_default=True,
    callback=_output_format,
    metavar="[table|json|csv]",
    help="How to print what was ingested (--report is an alias).",
)
@pass_app
def ingest(app: AppContext, files: tuple[Path, ...], fmt: str, **opts: Any) -> None:
    """Load metocean files (CSV, NetCDF, NDBC, GRIB) into the store, in one transaction.

    \b
    Examples:
      wxops ingest A.txt Ar.txt --site ndbc44007 --kind measured
      wxops ingest era5.nc --site field --lat 56.5 --lon 3.2 --max-distance-km 60
      wxops ingest 44005.txt --site 44005 --input-format ndbc --kind measured
      wxops ingest fc.csv --site field --kind forecast --issued 2026-12-14T12:00Z
      wxops ingest data/ds.waveh.5.grib --site gulf --kind forecast --lat 40 --lon -70

    Re-ingesting a file changes nothing; overlapping files merge.
    """
    from wxops.weather.ingest import ingest_advice, ingest_files

    if (opts["lat"] is None) != (opts["lon"] is None):
        raise click.UsageError("give both --lat and --lon, or neither")
    issued = opts.pop("issued")
    try:
        issued_ts = None
        if issued is not None:
            import pandas as pd

            issued_ts = pd.Timestamp(issued)
    except ValueError:
        raise InputError(f"--issued {issued!r}: not an ISO 8601 time") from None
    reports = ingest_files(
        app.store(),
        list(files),
        issued=issued_ts,
        fmt=opts.pop("fmt_in"),
        mapping=parse_mapping(opts.pop("mapping")),
        **opts,
    )
    if fmt == "table" and any(r.kind == "forecast" for r in reports):
        # an archive is one row per issue and member (1,790 for one ensemble file): the table
        # summarises each file's forecasts; --format json/csv and `wxops forecasts` list them
        emit(_forecast_summary(reports), fmt)
    else:
        emit([r.as_dict() for r in reports], fmt)
    for advice in ingest_advice(reports):
        click.echo(f"warning: {advice}", err=True)


def _forecast_summary(reports: list) -> list[dict]:
    """One row per file and dataset of the forecasts ingested (others as they are)."""
    rows: list[dict] = []
    groups: dict[tuple[str, str, str], list] = {}
    for r in reports:
        if r.kind == "forecast":
            groups.setdefault((r.file, r.site, r.dataset), []).append(r)
        else:
            rows.append(r.as_dict())
    for (file, site, dataset), rs in groups.items():
        issues = sorted({r.issued for r in rs if r.issued is not None})
        members = {r.member for r in rs if r.member is not None}
        leads = [
            (t - r.issued).total_seconds() / 3600.0
            for r in rs
            if r.issued is not None
            for t in (r.start, r.end)
            if t is not None
        ]
        status = sorted({r.status for r in rs})
        rows.append(
            {
                "file": file,
                "site": site,
                "dataset": dataset,
                "kind": "forecast",
                "status": ",".join(status),
                "issues": len(issues),
                "first_issue": issues[0] if issues else None,
                "last_issue": issues[-1] if issues else None,
                "members": len(members) or 1,
                "lead_h": f"{min(leads):g}..{max(leads):g}" if leads else "",
                "records": sum(r.n_records for r in rs),
                "inserted": sum(r.n_inserted for r in rs),
                "merged": sum(r.n_merged for r in rs),
                "variables": ",".join(sorted({v for r in rs for v in r.variables})),
                "qc_flagged": sum(sum(r.qc_flags.values()) for r in rs),
            }
        )
    if groups:
        click.echo(
            "forecasts summarised per file (each issue and member: "
            f"wxops forecasts {next(iter(groups))[1]} --dataset {next(iter(groups))[2]})",
            err=True,
        )
    return rows


@click.command()
@format_option
@pass_app
def sites(app: AppContext, fmt: str) -> None:
    """List the sites in the store with their datasets.

    \b
    Example:
      wxops sites --format json
    """
    emit(app.store(read_only=True).sites(), fmt)


@click.command()
@click.argument("site")
@param_options(
    (
        Param(
            "kind", "choice", "Dataset kind [default: the hindcast/measured one].", choices=KINDS
        ),
        _DATASET,
        Param("issued", "text", "Forecast issue ('latest' or ISO time) with --kind forecast."),
    )
)
@format_option
@pass_app
def info(
    app: AppContext, site: str, kind: str | None, dataset: str | None, issued: str | None, fmt: str
) -> None:
    """What a site holds: span, step, counts and missing per variable, gaps, QC flags, provenance.

    \b
    Example:
      wxops info ndbc44007 --format json
    """
    from wxops.weather.info import site_info

    summary = site_info(app.store(read_only=True), site, kind=kind, dataset=dataset, issued=issued)
    if fmt == "json":
        emit(summary, fmt)
        return
    rows = []
    for v, d in summary["variables"].items():
        row = {"variable": v, **{k: x for k, x in d.items() if k != "from"}}
        for source, n in d.get("from", {}).items():
            row[f"from {source}"] = n  # a spliced dataset: steps per source
        rows.append(row)
    if fmt == "csv":
        emit(rows, fmt)
        return
    click.echo(
        f"site {summary['site']}  ({summary['kind']} '{summary['dataset']}')"
        + (f"  lat {summary['lat']:g} lon {summary['lon']:g}" if summary["lat"] is not None else "")
    )
    step = "unknown (one sample)" if summary["step_h"] is None else f"{summary['step_h']:g} h"
    click.echo(
        f"span {summary['start']} .. {summary['end']}  ({summary['years']:.2f} years)  step "
        f"{step}  steps {summary['n_steps']}  stored {summary['n_samples']}"
    )
    emit(rows, "table")
    if summary["gaps"]:
        click.echo("\nlargest gaps")
        emit(summary["gaps"], "table")
    if len(summary["datasets"]) > 1:
        click.echo("\ndatasets of the site")
        emit(summary["datasets"], "table")
    click.echo("\nsources")
    emit(
        [
            {
                k: s[k]
                for k in (
                    "file",
                    "format",
                    "records",
                    "inserted",
                    "merged",
                    "first",
                    "last",
                    "sha256",
                )
            }
            | {"sha256": s["sha256"][:12]}
            for s in summary["sources"]
        ],
        "table",
    )


@click.command()
@click.argument("site")
@click.option(
    "--to",
    "target",
    required=True,
    type=OutputFile([".csv", ".parquet", ".nc"]),
    help="Output file: .csv, .parquet or .nc (CF NetCDF).",
)
@param_options(
    (
        Param("kind", "choice", "Dataset kind.", choices=KINDS),
        _DATASET,
        Param("start", "time", "First time (ISO, UTC)."),
        Param("end", "time", "Last time (ISO, UTC)."),
        Param("no_qc", "flag", "Keep values outside the QC ranges."),
    )
)
@pass_app
def export(
    app: AppContext,
    site: str,
    target: Path,
    kind: str | None,
    dataset: str | None,
    start: str | None,
    end: str | None,
    no_qc: bool,
) -> None:
    """Write a site's series to CSV, Parquet or NetCDF (stored steps only, UTC).

    \b
    Example:
      wxops export ndbc44007 --to ndbc44007.nc
    """
    suffix = target.suffix.lower()
    if suffix not in (".csv", ".parquet", ".nc"):
        raise InputError(
            f"{target}: unknown export format {suffix or '(none)'}: use .csv, .parquet or .nc"
        )
    if not target.parent.is_dir():
        raise InputError(f"{target}: folder {target.parent} does not exist")
    store = app.store(read_only=True)
    kw = dict(kind=kind, dataset=dataset, regular=False, qc=not no_qc)
    if suffix == ".nc":
        data = store.dataset(site, None, start, end, **kw)
    else:
        data = store.series(site, None, start, end, **kw)
        data.attrs = {}
    from wxops.files import write_with

    write_with(target, lambda tmp: _write_export(data, suffix, tmp))
    click.echo(f"wrote {target}", err=True)


def _write_export(data, suffix: str, path: Path) -> None:
    if suffix == ".nc":
        data.to_netcdf(path)
    elif suffix == ".csv":
        df = data.copy()
        df.index = df.index.strftime("%Y-%m-%dT%H:%M:%SZ").rename("time")
        df.to_csv(path)
    else:
        data.reset_index().to_parquet(path, index=False)


@click.command()
@click.argument("site")
@spec_options(SPLICE)
@format_option
@pass_app
def splice(app: AppContext, site: str, fmt: str, **values: Any) -> None:
    """Complete a measured series from a hindcast of the same site, as a new dataset.

    Each step and variable takes the primary's value when present (and within QC), else the
    fill's value at the same time. Which source every value came from is stored (see `wxops
    info SITE --dataset NAME`); any analysis takes the result with `--dataset NAME`. On the
    overlap the mean difference and correlation per variable are printed, with a warning when
    the two differ systematically.

    \b
    Example:
      wxops splice buoy --primary measured --fill nora10 --as buoy_filled
      wxops persistence buoy --dataset buoy_filled --hs 1.5
    """
    params, kernel = spec_params(SPLICE, values)
    result = SPLICE.run(app.store(), site, **kernel)
    for w in result.warnings:
        click.echo(f"warning: {w}", err=True)
    if fmt == "json":
        emit(
            {
                "site": result.site,
                "dataset": result.name,
                "kind": result.kind,
                "primary": result.primary,
                "fill": result.fill,
                "n_steps": result.n_steps,
                "variables": result.table,
                "warnings": result.warnings,
            },
            fmt,
        )
        return
    emit(
        result.table,
        fmt,
        title=f"site {site}: dataset '{params['name']}' ({result.kind}, {result.n_steps} steps) = "
        f"'{params['primary']}' completed from '{params['fill']}'",
    )


COMMANDS: list[click.Command] = [ingest, sites, info, export, splice]
