"""``wxops campaign SITE NETWORK.toml``: start months (or weeks) of a campaign ranked (RP-H103 8.5.3)."""

from __future__ import annotations

from pathlib import Path

import click

from wxops.commands.activities_options import (
    _alpha_option,
    _censored_text,
    _check_standard,
    _perturb_option,
    _series,
    _site_options,
    _spread,
    _standard_option,
    _starts_option,
    network_params,
    parse_alpha,
)
from wxops.commands.synth import campaign_bands
from wxops.context import AppContext, pass_app
from wxops.output import apply_options, emit, format_option
from wxops.weather.choices import CAMPAIGN_BY, RANK_BY
from wxops.weather.errors import InputError

__all__ = ["campaign_cmd"]


@click.command("campaign")
@click.argument("site")
@click.argument(
    "network_file", metavar="NETWORK.toml", type=click.Path(dir_okay=False, path_type=Path)
)
@click.option(
    "--by",
    type=click.Choice(CAMPAIGN_BY),
    default="month",
    show_default=True,
    help="Rank start weeks or start months.",
)
@_starts_option
@_alpha_option
@_standard_option
@_perturb_option
@click.option(
    "--rank-by",
    type=click.Choice(RANK_BY),
    default="p50",
    show_default=True,
    help="Rank by P50 or P90 duration, or (fleet files) P50/P90 cost.",
)
@click.option(
    "--compare",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    metavar="B.toml",
    help="Compare NETWORK.toml (A) with B (fleets or networks) start by start: only starts "
    "uncensored in both; percentiles of the per-start differences A - B and the share of "
    "starts where A is faster / cheaper.",
)
@apply_options(_site_options)
@format_option
@pass_app
def campaign_cmd(
    app: AppContext,
    site: str,
    network_file: Path,
    by: str,
    starts: str,
    alpha_text: str | None,
    standard: str | None,
    perturb_text: str | None,
    rank_by: str,
    compare: Path | None,
    kind: str | None,
    dataset: str | None,
    start_months: str | None,
    max_gap_h: float,
    gaps: str,
    fmt: str,
) -> None:
    """Rank start months (or weeks) of a campaign by P50, then P90 duration, then P50 waiting.

    \b
    Examples:
      wxops campaign nora10 data/examples/network_campaign.toml --start-months Mar-Sep
      wxops campaign nora10 campaign.toml --by week --format csv
      wxops campaign nora10 campaign.toml --start-months Apr-Aug --perturb sd=0.2,n=20,seed=1
      wxops campaign nora10 data/examples/campaign_fleet.toml --rank-by cost_p50
      wxops campaign nora10 two_vessels.toml --compare one_vessel.toml

    With --perturb the ranking (on the record) gains the spread of each
    period's P50 and P90 across realisations of the record plus Hs error.
    """
    from wxops.activities import rank_campaign, select_starts, simulate
    from wxops.activities.fleet.io import is_fleet_file
    from wxops.activities.perturb import parse_perturb

    if compare is not None:  # docs/methods.md 9: a paired comparison, fleets or networks
        from wxops.commands import fleet

        fleet.refuse_network_options(perturb=perturb_text)
        _check_standard(standard)
        if rank_by != "p50":
            raise InputError("--rank-by: not used with --compare (the comparison is paired)")
        return fleet.compare_campaigns(
            app,
            site,
            network_file,
            compare,
            by=by,
            starts=starts,
            kind=kind,
            dataset=dataset,
            start_months=start_months,
            max_gap_h=max_gap_h,
            gaps=gaps,
            fmt=fmt,
            alpha=parse_alpha(alpha_text),
            standard=standard,
        )
    if is_fleet_file(network_file):  # [[vessel]] tables: a fleet campaign (docs/methods.md 9)
        from wxops.commands import fleet

        fleet.refuse_network_options(perturb=perturb_text)
        _check_standard(standard)
        return fleet.campaign(
            app,
            site,
            network_file,
            by=by,
            starts=starts,
            rank_by=rank_by,
            compare=compare,
            kind=kind,
            dataset=dataset,
            start_months=start_months,
            max_gap_h=max_gap_h,
            fmt=fmt,
            gaps=gaps,
            alpha=parse_alpha(alpha_text),
            standard=standard,
        )
    if rank_by.startswith("cost"):
        raise InputError("--rank-by cost_*: for fleet files ([[vessel]] tables)")
    net, alpha, _ = network_params(network_file, alpha_text, standard, None)
    spec = parse_perturb(perturb_text) if perturb_text else None
    series = _series(app, site, kind, dataset)
    st = select_starts(series.index, starts, start_months)
    res = simulate(
        series, net, starts=st, alpha=alpha, max_gap_h=max_gap_h, standard=standard, gaps=gaps
    )
    ranked = rank_campaign(res, by=by, rank_by=rank_by)
    ranked = campaign_bands(app, series, res, by, ranked)  # a synthetic record: P50/P90 bands
    if spec is not None:
        spread = _spread(series, net, spec, st, by, alpha, max_gap_h, standard, gaps)
        keep = ["period", "p50_h_p10", "p50_h_p90", "p90_h_p10", "p90_h_p90"]
        ranked = ranked.merge(spread[keep], on="period", how="left")
    if fmt == "json":
        out = {
            "network": net.name,
            "site": site,
            "method": res.method,
            "gaps": res.gaps,
            "n_starts": res.n_starts,
            **res.censored_counts(),
            "base_duration_h": res.base_h,
            "by": by,
            "censoring_warnings": res.censoring_warnings(by),
            "ranking": ranked,
        }
        if res.notes:
            out["notes"] = list(res.notes)
        if spec is not None:
            out["perturbation"] = {
                "sd_m": spec.sd_m,
                "bias_m": spec.bias_m,
                "n": spec.n,
                "seed": spec.seed,
            }
        emit(out, fmt)
        return
    if fmt == "table":
        click.echo(
            f"campaign {net.name!r} ({len(net)} activities) on {site}: {res.n_starts} starts, "
            f"{_censored_text(res)}; without weather {res.base_h:g} h; best start first"
        )
        for note in res.notes:
            click.echo(f"  {note}")
        for w in res.censoring_warnings(by):
            click.echo(f"  warning: {w}")
        if spec is not None:
            click.echo(
                f"  perturbed: hs + N({spec.bias_m:g}, {spec.sd_m:g}) m, {spec.n} realisations; "
                "p50_h_p10/p90 = P10/P90 of the period's P50 across realisations"
            )
    emit(ranked, fmt)
