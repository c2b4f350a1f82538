"""``wxops verify``: replay archived forecast issues against what happened (docs/methods.md 11)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from wxops.activities.gonogo.analyses import VERIFY
from wxops.commands.verify_fit import fit_errors_option
from wxops.context import AppContext, pass_app
from wxops.options import spec_options, spec_params
from wxops.output import TABLE_SUFFIXES, emit, format_option, to_jsonable
from wxops.params import OutputFile

if TYPE_CHECKING:  # the result type only; the library loads inside the command
    from wxops.activities.verify import Verification

__all__ = ["COMMANDS"]


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.1f} %"


def _g(x: float | None) -> str:
    return "?" if x is None else f"{x:g}"


def _lead_text(res: Verification) -> str:
    """The lead time of the decisions (planned start minus issue) and how the start was chosen."""
    lead = res.lead_summary()
    if lead["min"] is None:
        span = "no decision with truth"
    elif lead["min"] == lead["max"]:
        span = f"{_g(lead['min'])} h for every issue"
    else:
        span = f"{_g(lead['min'])} .. {_g(lead['max'])} h (median {_g(lead['median'])} h)"
    return f"planned start: {res.start_rule}; lead time (planned start - issue): {span}"


def _print_table(res: Verification, d: dict) -> None:
    """The table format: the headline, the contingency table, the rates and the curve."""
    import pandas as pd

    click.echo(
        f"{res.operation}: forecast {res.forecast_dataset!r}, rule {res.rule}, T_R {res.t_r_h:g} h; "
        f"{res.n_issues} issues with truth, {res.n_no_truth} without (truth gaps up to "
        f"{res.max_gap_h:g} h filled: {res.truth_filled_steps} values)"
    )
    click.echo(_lead_text(res))
    head = [
        {"": "GO", "safe": res.go_safe, "exceeded": res.go_exceed},
        {"": "NO-GO", "safe": res.nogo_safe, "exceeded": res.nogo_exceed},
    ]
    emit(head, "table")
    click.echo(
        f"exceed_rate {_pct(res.exceed_rate)} (GO into an exceedance), lost_rate "
        f"{_pct(res.lost_rate)} (NO-GO on a safe window), lost opportunity "
        f"{res.lost_opportunity_h:g} h\n"
    )
    curve = pd.DataFrame(d["curve"])
    for c in ("exceed_rate", "lost_rate"):
        curve[c] = [_pct(x) for x in curve[c]]
    emit(curve, "table")


def _write_issues(res: Verification, path: Path) -> None:
    """The per-issue decisions and outcomes (with ``lead_h``), CSV or Parquet by suffix."""
    from wxops.output import write_table

    write_table(res.issues, path, time_cols=["issued", "start"])
    click.echo(f"wrote {path} ({len(res.issues)} issues)", err=True)


@click.command()
@fit_errors_option
@click.argument("site")
@click.argument("operation", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@spec_options(VERIFY)
@click.option(
    "--issues",
    "issues_csv",
    type=OutputFile(TABLE_SUFFIXES),
    default=None,
    help="Write the per-issue decisions, lead times and outcomes to this CSV or Parquet file.",
)
@format_option
@pass_app
def verify(
    app: AppContext, site: str, operation: Path, issues_csv: Path | None, fmt: str, **values: Any
) -> None:
    """Replay every archived forecast issue against the truth: contingency table, rates, lost hours,
    and the trade-off curve between exceedance risk and lost opportunity.

    The planned start of each issue follows the operation's start_at rule (else the issue's first
    step); its lead time (planned start - issue) is printed and in --issues. The truth's gaps up
    to --max-gap-h are filled (docs/methods.md 1.3); an issue whose window the filled truth still
    misses counts in n_no_truth.

    \b
    Examples:
      wxops verify field data/examples/operation_ensemble_lift.toml --forecast-dataset ens --truth-dataset buoy
      wxops verify field lift.toml --truth-dataset buoy --rule alpha --alpha 0.6,0.7,0.8,0.9,1 --format json
      wxops verify field lift.toml --forecast-dataset ens --truth-dataset buoy --fit-errors
    """
    import pandas as pd

    from wxops.activities.gonogo.operation import load_operation

    _params, kernel = spec_params(VERIFY, values)
    res = VERIFY.run(app.store(read_only=True), site, load_operation(operation), **kernel)
    if issues_csv is not None:
        _write_issues(res, issues_csv)
    d = to_jsonable(res.to_dict())
    if fmt == "json":
        emit(d, fmt)
    elif fmt == "csv":
        emit(pd.DataFrame(d["curve"]), fmt)
    else:
        _print_table(res, d)


COMMANDS: list[click.Command] = [verify]
