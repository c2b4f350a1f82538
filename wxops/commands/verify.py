"""``wxops verify``: replay archived forecast issues against what happened (docs/methods.md 11)."""

from __future__ import annotations

from pathlib import Path

import click

from wxops.commands.verify_fit import fit_errors_option
from wxops.context import AppContext, pass_app
from wxops.output import emit, format_option, to_jsonable
from wxops.weather.choices import GONOGO_RULES, TRUTH_KINDS

__all__ = ["COMMANDS"]


def _grid(
    ctx: click.Context, param: click.Parameter, value: str | None
) -> tuple[float, ...] | None:
    if value is None:
        return None
    try:
        out = tuple(float(x) for x in value.split(",") if x.strip())
    except ValueError:
        raise click.BadParameter(
            f"{value!r}: comma-separated numbers expected (e.g. 0.6,0.7,0.8)"
        ) from None
    if not out or not all(0 <= x <= 1 for x in out):
        raise click.BadParameter(f"{value!r}: values in [0, 1] expected")
    return out


@click.command()
@fit_errors_option
@click.argument("site")
@click.argument("operation", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option(
    "--forecast-dataset", default=None, help="Forecast dataset name [default: every forecast]."
)
@click.option(
    "--truth-dataset", required=True, help="Measured/hindcast dataset that says what happened."
)
@click.option(
    "--truth-kind",
    type=click.Choice(TRUTH_KINDS),
    default=None,
    help="Kind of the truth dataset (when the name is ambiguous).",
)
@click.option(
    "--rule",
    type=click.Choice(GONOGO_RULES),
    default=None,
    help="Decision rule [default: the operation's; alpha without p_accept].",
)
@click.option(
    "--alpha",
    "alpha_grid",
    callback=_grid,
    default=None,
    metavar="A1,A2,...",
    help="Sweep these alpha values (OP_WF = alpha x OP_LIM for every limit) for the curve.",
)
@click.option(
    "--p-accept",
    "p_grid",
    callback=_grid,
    default=None,
    metavar="P1,P2,...",
    help="Sweep these p_accept values for the curve (one value: also the headline p_accept).",
)
@click.option(
    "--issues",
    "issues_csv",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write the per-issue decisions and outcomes to this CSV file.",
)
@format_option
@pass_app
def verify(
    app: AppContext,
    site: str,
    operation: Path,
    forecast_dataset: str | None,
    truth_dataset: str,
    truth_kind: str | None,
    rule: str | None,
    alpha_grid,
    p_grid,
    issues_csv: Path | None,
    fmt: str,
) -> None:
    """Replay every archived forecast issue against the truth: contingency table, rates, lost hours,
    and the trade-off curve between exceedance risk and lost opportunity.

    The planned start of each issue follows the operation's start_at rule (else the issue's first
    step); an issue without truth over its whole window counts in n_no_truth.

    \b
    Examples:
      wxops verify field data/examples/operation_ensemble_lift.toml --forecast-dataset ens --truth-dataset buoy
      wxops verify field lift.toml --truth-dataset buoy --rule alpha --alpha 0.6,0.7,0.8,0.9,1 --format json
      wxops verify field lift.toml --forecast-dataset ens --truth-dataset buoy --fit-errors
    """
    import pandas as pd

    from wxops.activities.gonogo_operation import load_operation
    from wxops.activities.verify_store import verify_from_store

    op = load_operation(operation)
    store = app.store(read_only=True)
    p_accept = p_grid[0] if p_grid is not None and len(p_grid) == 1 else None
    res = verify_from_store(
        store,
        site,
        op,
        truth_dataset=truth_dataset,
        forecast_dataset=forecast_dataset,
        truth_kind=truth_kind,
        rule=rule,
        alpha_grid=alpha_grid,
        p_grid=p_grid if p_grid is not None and len(p_grid) > 1 else None,
        p_accept=p_accept,
    )
    if issues_csv is not None:
        res.issues.assign(
            issued=res.issues["issued"].dt.strftime("%Y-%m-%dT%H:%M:%SZ"),
            start=res.issues["start"].dt.strftime("%Y-%m-%dT%H:%M:%SZ"),
        ).to_csv(issues_csv, index=False)
        click.echo(f"wrote {issues_csv} ({len(res.issues)} issues)", err=True)
    d = to_jsonable(res.to_dict())
    if fmt == "json":
        emit(d, fmt)
        return
    pct = lambda x: "n/a" if x is None else f"{100 * x:.1f} %"
    head = [
        {"": "GO", "safe": res.go_safe, "exceeded": res.go_exceed},
        {"": "NO-GO", "safe": res.nogo_safe, "exceeded": res.nogo_exceed},
    ]
    if fmt == "csv":
        emit(pd.DataFrame(d["curve"]), fmt)
        return
    click.echo(
        f"{res.operation}: rule {res.rule}, T_R {res.t_r_h:g} h; {res.n_issues} issues with truth, "
        f"{res.n_no_truth} without"
    )
    emit(head, "table")
    click.echo(
        f"exceed_rate {pct(res.exceed_rate)} (GO into an exceedance), lost_rate {pct(res.lost_rate)} "
        f"(NO-GO on a safe window), lost opportunity {res.lost_opportunity_h:g} h\n"
    )
    curve = pd.DataFrame(d["curve"])
    for c in ("exceed_rate", "lost_rate"):
        curve[c] = [pct(x) for x in curve[c]]
    emit(curve, "table")


COMMANDS: list[click.Command] = [verify]
