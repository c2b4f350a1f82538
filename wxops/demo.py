"""``wxops demo``: the main job on the bundled data, end to end, offline.

Creates a store in the output folder, ingests the bundled series, runs every
analysis the product has and writes each result there (CSV/JSON, plots and the
report). Each step is a function ``(ctx) -> list[str]`` returning the lines it
prints; the list :data:`STEPS` is the job.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from wxops.bundled import BUNDLED, examples_dir
from wxops.files import write_file
from wxops.output import to_jsonable
from wxops.reports.cells import latlon_text
from wxops.weather.info import site_info
from wxops.weather.ingest import ingest_files
from wxops.weather.store import Store

__all__ = ["DemoContext", "run_demo", "STEPS"]


@dataclass
class DemoContext:
    """What the demo steps share: the output folder, the store and the files written."""

    out: Path
    store: Store
    written: list[Path] = field(default_factory=list)

    def write_json(self, name: str, data: object) -> Path:
        path = write_file(self.out / name, json.dumps(to_jsonable(data), indent=2) + "\n")
        self.written.append(path)
        return path

    def write_csv(self, name: str, frame: pd.DataFrame) -> Path:
        path = write_file(
            self.out / name,
            frame.to_csv(index=not frame.index.equals(__import__("pandas").RangeIndex(len(frame)))),
        )
        self.written.append(path)
        return path


def step_ingest(ctx: DemoContext) -> list[str]:
    lines = []
    for b in BUNDLED:
        reports = b.ingest(ctx.store)
        n = sum(r.n_inserted for r in reports)
        lines.append(
            f"ingested {b.site}: {len(b.files)} file(s), {n} time steps ({b.kind}, {b.provider})"
        )
    return lines


def step_info(ctx: DemoContext) -> list[str]:
    lines = []
    for b in BUNDLED:
        info = site_info(ctx.store, b.site)
        ctx.write_json(f"info_{b.site}.json", info)
        vars_ = ", ".join(f"{v} {d['count']}" for v, d in info["variables"].items())
        lines.append(
            f"{b.site}: {info['start']} .. {info['end']}, step {info['step_h']:g} h, "
            f"{info['n_steps']} steps; valid values: {vars_}"
        )
    return lines


def step_persistence(ctx: DemoContext) -> list[str]:
    import warnings

    from wxops.weather.errors import RecordLengthWarning
    from wxops.weather.extremes.analysis import return_levels
    from wxops.weather.persistence import persistence_table
    from wxops.weather.windows import window_table

    df = ctx.store.series("nora10")
    pers = persistence_table(
        df,
        ["hs < 1", "hs < 1.5", "hs < 2", "hs < 2.5", "hs < 2 and wind_speed < 12"],
        by=("all", "month"),
    )
    ctx.write_csv("persistence_nora10.csv", pers)
    win = window_table(
        df, ["hs < 2", "hs < 2 and wind_speed < 12"], [6, 12, 24, 48, 72], by="month"
    )
    ctx.write_csv("windows_nora10.csv", win)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RecordLengthWarning)
        ext = pd.concat(
            [return_levels(df, "hs", by="all"), return_levels(df, "hs", by="season")],
            ignore_index=True,
        )
    ctx.write_csv("extremes_nora10.csv", ext)
    lines = []
    # one row per criterion: a dict per row (``.loc`` of a label may also be a frame)
    a = pers[pers["period"] == "all"].set_index("criterion").to_dict("index")
    for c in ("hs < 1.5", "hs < 2.5"):
        r = a[c]
        lines.append(
            f"{c}: {int(r['Nc'])} calms, mean {r['tau_c_h']:.1f} h (Weibull scale "
            f"{r['weibull_calm']['scale_h']:.1f} h, shape {r['weibull_calm']['shape']:.2f})"
        )
    w = win[(win["criterion"] == "hs < 2") & (win["duration_h"] == 24)].set_index("period")
    w_rows = w.to_dict("index")
    for m in ("Jan", "Jul"):
        r = w_rows[m]
        lines.append(
            f"24 h window with hs < 2 in {m}: p_window {r['p_window']:.2f}, wait mean {r['wait_mean_h']:.0f} h,"
            f" P90 {r['wait_p90_h']:.0f} h"
        )
    yr = ext[ext["period"] == "all"].set_index("return_period_y")
    lines.append(
        "return-period Hs (year): "
        + ", ".join(f"{int(k)} y {v:.1f} m" for k, v in zip(yr.index, yr["value"]))
    )
    lines += [f"note: {w.message}" for w in caught]
    return lines


def step_simulate(ctx: DemoContext) -> list[str]:
    from wxops.activities.aggregate import rank_campaign, summary_dict
    from wxops.activities.network import load_network
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import select_starts

    series = ctx.store.series("nora10")
    net = load_network(examples_dir() / "network_module_lift.toml")
    res = simulate(series, net)
    summary = summary_dict(res, by="month", deadline_h=168, site="nora10")
    ctx.write_json("simulate_module_lift.json", summary)
    ctx.write_csv("simulate_module_lift_starts.csv", res.per_start())
    by = {p["period"]: p for p in summary["by_period"]}
    lines = [
        f"network '{net.name}' on nora10: {summary['n_starts']} daily starts, {summary['n_censored']} censored"
    ]
    for m in ("Jan", "Apr", "Jun", "Oct"):
        p = by[m]
        lines.append(
            f"  start in {m}: duration P10/P50/P90 {p['p10_h']:.0f}/{p['p50_h']:.0f}/{p['p90_h']:.0f} h, "
            f"waiting on weather P50 {p['wow_p50_h']:.0f} h"
        )
    camp_net = load_network(examples_dir() / "network_campaign.toml")
    camp = simulate(series, camp_net, starts=select_starts(series.index, "daily", "Mar-Sep"))
    ranking = rank_campaign(camp, by="month")
    ctx.write_csv("campaign_ranking.csv", ranking)
    best = ranking.iloc[0]
    lines.append(
        f"campaign '{camp_net.name}' ({len(camp_net.activities)} activities): best start month "
        f"{best['period']} (P50 {best['p50_h']:.0f} h, P90 {best['p90_h']:.0f} h)"
    )
    return lines


def step_operability(ctx: DemoContext) -> list[str]:
    from wxops.operability.liftoff import barge_hit
    from wxops.operability.limits import load_limit_table
    from wxops.operability.operability import operability, table_8_2
    from wxops.operability.scatter_summary import scatter_report

    ex = examples_dir()
    moonpool = [load_limit_table(ex / f"limit_moonpool_zs{z}.csv") for z in ("050", "075", "100")]
    crane = load_limit_table(ex / "limit_crane_tip.csv")
    lines = []
    for site, period, tables in (
        ("ndbc44007", "tz", [*moonpool, crane]),
        ("nora10", "tp", moonpool),
    ):
        df = ctx.store.series(site)
        data, table = scatter_report(df, site=site, period=period, values="ppt", limits=tables)
        ctx.write_json(f"scatter_{site}.json", data)
        ctx.write_csv(f"scatter_{site}.csv", table)
        res = operability(df, tables, by="month", method="both")
        ctx.write_csv(f"operability_{site}.csv", res)
        t82 = table_8_2(res)
        ctx.write_csv(f"table_8_2_{site}.csv", t82)
        lines.append(
            f"{site}: Hs x {period.capitalize()} scatter of {data['n_steps']} sea states; Table 8-2 form:"
        )
        for _, row in t82.iterrows():
            lines.append(
                f"  {row['criterion']:<26} operability {row['operability_pct']:5.1f} %  "
                f"downtime {row['downtime_pct']:5.1f} %"
            )
    hit = barge_hit(0.3, 7.0, 0.001)
    lines.append(
        f"9.5.2 lift-off (U 0.3 m/s, Tz 7 s, P < 0.001): tau {hit.tau:.3f}, sigma_max "
        f"{hit.sigma_max_m:.3f} m, Hs_max {hit.hs_max_m:.2f} m"
    )
    return lines


def step_gonogo(ctx: DemoContext) -> list[str]:
    from wxops.activities.gonogo.operation import load_operation
    from wxops.activities.gonogo.store import gonogo_from_store
    from wxops.weather.hindcast_forecast import hindcast_as_forecast

    # No real forecast ships with wxops: two issues are cut from the hindcast, labelled as such.
    s = ctx.store.series(
        "nora10", ["hs", "tp", "wind_speed", "wave_dir"], "1979-12-01", "1979-12-31"
    )
    fc = hindcast_as_forecast(s, ["1979-12-15T00:00Z", "1979-12-15T12:00Z"], horizon_h=84)
    folder = ctx.out / "forecasts"
    folder.mkdir(exist_ok=True)
    files = []
    for _, g in fc.groupby("issued"):
        issued = pd.Timestamp(g["issued"].iloc[0])  # the group key, typed as any scalar
        path = folder / f"nora10_hindcast_as_forecast_{issued:%Y%m%dT%H%MZ}.csv"
        write_file(path, g.to_csv(index=False))
        files.append(path)
    ingest_files(ctx.store, files, site="nora10", kind="forecast", dataset="met", progress=False)
    lines = [
        f"{len(files)} forecast issues (hindcast-as-forecast, NOT real forecasts) ingested into nora10"
    ]
    for name in ("operation_spool_lift.toml", "operation_module_lift.toml"):
        op = load_operation(examples_dir() / name)
        res = gonogo_from_store(ctx.store, "nora10", op, now="1979-12-15T14:00Z", dataset="met")
        d = res.to_dict()
        ctx.write_json(f"gonogo_{name.removeprefix('operation_').removesuffix('.toml')}.json", d)
        lines.append(
            f"{d['operation']}: {d['decision']} for {d['planned_start']} (T_R {d['t_r_h']:g} h); "
            f"earliest GO {d['earliest_go'] or 'none within the forecast'}"
        )
        reason = d["reason"]
        lines.append(f"  reason: {reason if len(reason) <= 150 else reason[:147] + '...'}")
    return lines


def step_report(ctx: DemoContext) -> list[str]:
    from wxops.reports.build import build_report

    rep = build_report(
        ctx.store, "nora10", examples_dir() / "report.toml", keep_going=True, render=("html", "pdf")
    )
    try:
        paths = [
            write_file(ctx.out / "report_nora10.html", rep.html()),
            write_file(ctx.out / "report_nora10.pdf", rep.pdf()),
            write_file(ctx.out / "report_nora10_tables.xlsx", rep.excel()),
        ]
    finally:
        rep.close()
    ctx.written += paths
    return [f"wrote {p}" for p in paths] + [
        f"section {s.key} FAILED: {s.error}" for s in rep.failed()
    ]


def step_fleet(ctx: DemoContext) -> list[str]:
    """The 60-monopile campaign with a jack-up and a feeder against the jack-up alone (docs/methods.md 9)."""
    from wxops.activities.fleet.io import load_fleet
    from wxops.activities.fleet.simulate import simulate_fleet
    from wxops.activities.fleet.summaries import compare_fleets, fleet_summary

    series = ctx.store.series("nora10")
    two = load_fleet(examples_dir() / "campaign_fleet.toml")
    one = load_fleet(examples_dir() / "campaign_one_vessel.toml")
    res_two = simulate_fleet(series, two)
    res_one = simulate_fleet(series, one, starts=res_two.start)
    ctx.write_csv("fleet_by_month.csv", fleet_summary(res_two))
    ctx.write_csv("fleet_starts.csv", res_two.per_start())
    cmp = compare_fleets(res_one, res_two).set_index("period")
    by = fleet_summary(res_two).set_index("period")
    ctx.write_csv("fleet_one_vs_two.csv", cmp.reset_index())
    lines = [
        f"fleet '{two.name}' on nora10: {res_two.n_starts} daily starts, {res_two.n_censored} censored; "
        f"without weather {res_two.base_h:g} h, {res_two.base_cost / 1e6:.1f} M {two.currency}"
    ]
    for m in ("Apr", "Jul"):
        r, c = by.loc[m], cmp.loc[m]
        lines.append(
            f"  start in {m}: P50 {r['p50_h']:.0f} h, cost P10/P50/P90 {r['cost_p10'] / 1e6:.1f}/"
            f"{r['cost_p50'] / 1e6:.1f}/{r['cost_p90'] / 1e6:.1f} M {two.currency}, CO2 P50 "
            f"{r['co2_p50_t']:.0f} t; jack-up alone: P50 {c['p50_h_a']:.0f} h, cost P50 "
            f"{c['cost_p50_a'] / 1e6:.1f} M (cheaper in {c['p_a_cheaper_years']:.0%} of the years)"
        )
    return lines


def step_decide(ctx: DemoContext) -> list[str]:
    """January and July starts decided on forecasts beside perfect foresight, and the alpha
    trade-off (docs/methods.md 13): synthetic forecasts drawn from the record, 20 realisations."""
    from wxops.activities.decide import DecisionRule, SyntheticForecasts, decide, parse_error
    from wxops.activities.decide.run import sweep
    from wxops.activities.network import load_network
    from wxops.activities.starts import select_starts

    series = ctx.store.series("nora10")
    net = load_network(examples_dir() / "network_module_lift.toml")
    starts = select_starts(series.index, "daily", "Jan,Jul")
    forecasts = SyntheticForecasts(
        parse_error("s0=0.15,s1=0.05,rho=0.8,bias=0"), issue_every_h=12.0, seed=1
    )
    rule = DecisionRule(rule="alpha")
    res = decide(series, net, forecasts, starts=starts, rule=rule, realisations=20)
    table = res.summary(by="month").set_index("period")
    ctx.write_csv("decide_by_month.csv", table.reset_index())
    curve, _ = sweep(
        series,
        net,
        forecasts,
        "alpha",
        [0.6, 0.8, 1.0],
        by="all",
        rule=rule,
        starts=starts,
        realisations=20,
    )
    ctx.write_csv("decide_tradeoff.csv", curve)
    lines = [
        f"network '{net.name}' on nora10: {res.n_starts} starts x {res.realisations} "
        f"realisations decided on {res.forecast}"
    ]
    for m in ("Jan", "Jul"):
        r = table.loc[m]
        lines.append(
            f"  start in {m}: P50/P90 {r['p50_h']:.0f}/{r['p90_h']:.0f} h decided on forecasts, "
            f"{r['p50_h_perfect']:.0f}/{r['p90_h_perfect']:.0f} h with perfect foresight; "
            f"P(a start meets an exceedance) {r['p_exceed_start']:.2f}"
        )
    points = ", ".join(
        f"alpha {a:g}: P(exceedance) {p:.2f}, P90 {h:.0f} h"
        for a, p, h in zip(curve["value"], curve["p_exceed_start"], curve["p90_h"])
    )
    lines.append(f"  alpha trade-off over all starts: {points}")
    return lines


#: the position the bundled NWS GRIB2 forecast is read at (open sea south of New England) [deg N, deg E]
NWS_POSITION = (40.0, -70.0)


def step_grib(ctx: DemoContext) -> list[str]:
    """The bundled REAL NWS GRIB2 wave forecast (data/README.md) ingested at a stated position (docs/methods.md 7)."""
    from wxops.bundled import data_dir

    lat, lon = NWS_POSITION
    [r] = ingest_files(
        ctx.store,
        [data_dir() / "ds.waveh.5.grib"],
        site="nws",
        kind="forecast",
        dataset="nws-grib",
        lat=lat,
        lon=lon,
        progress=False,
    )
    issued, valid = r.issued, r.start
    assert issued is not None and valid is not None, "a GRIB forecast has issue and valid times"
    lead_h = (valid - issued) / pd.Timedelta(hours=1)
    p = r.point or {
        "lat": lat,
        "lon": lon,
        "distance_km": 0.0,
    }  # a one-point file: the point itself
    ctx.write_json("grib_nws.json", r.as_dict() | {"lead_h": lead_h, "point": p})
    return [
        f"NWS GRIB2 (real, ds.waveh.5.grib) at {latlon_text(lat, lon, 'g')}: issued {issued:%Y-%m-%dT%H:%MZ}, "
        f"lead {lead_h:g} h (valid {valid:%Y-%m-%dT%H:%MZ}), {', '.join(r.variables)}",
        f"  nearest sea point (nearest grid point with a value) {latlon_text(p['lat'], p['lon'], '.4f')}, "
        f"{p['distance_km']:.1f} km away",
    ]


STEPS: list[tuple[str, Callable[[DemoContext], list[str]]]] = [
    ("ingest the bundled series", step_ingest),
    ("summarise the store", step_info),
    ("persistence, weather windows and extremes (RP-H103 8.2.2, 8.5)", step_persistence),
    ("scatter diagrams and operability (RP-H103 8.2.2, Tables 8-1/8-2)", step_operability),
    ("simulate activity networks for every start date (RP-H103 8.5.3)", step_simulate),
    ("forecast go/no-go with alpha-factor limits (RP-H103 8.6, OS-H101)", step_gonogo),
    ("write the report (HTML, PDF) and its tables (Excel)", step_report),
    (
        "fleet campaign: vessels, trips, cost and CO2, one vessel against two (docs/methods.md 9)",
        step_fleet,
    ),
    ("a real NWS GRIB2 wave forecast: issue, lead, nearest sea point", step_grib),
    (
        "a campaign decided on forecasts: January and July, against perfect foresight "
        "(docs/methods.md 13)",
        step_decide,
    ),
]


def run_demo(out: Path, *, echo: Callable[[str], None] = print) -> DemoContext:
    """Run every demo step into ``out`` (created; an existing demo store there is replaced)."""
    out.mkdir(parents=True, exist_ok=True)
    db = out / "wxops.duckdb"
    for stale in (db, db.with_suffix(".duckdb.wal")):
        stale.unlink(missing_ok=True)
    with Store(db) as store:
        ctx = DemoContext(out=out, store=store)
        for title, step in STEPS:
            t0 = time.perf_counter()
            lines = step(ctx)
            echo(f"== {title} ({time.perf_counter() - t0:.1f} s)")
            for line in lines:
                echo(f"   {line}")
    echo(f"store: {db}")
    echo(f"results: {out} ({len(ctx.written)} files)")
    return ctx
