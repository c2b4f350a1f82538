"""``wxops limits from-rao|from-response|barge-hit|slack-sling``: limiting-Hs tables by Tz.

From responses (RP-H103 8.2.2), lift-off from a barge (9.5.2) and the slack-sling criterion
(4.3-4.4), written as CSV for ``--limit``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

from wxops.options import param_options
from wxops.output import apply_options, emit, format_option
from wxops.params import MAX_HOURS, OutputFile
from wxops.weather.analysis import Param
from wxops.weather.choices import RAO_CONVENTIONS, RESPONSE_CONVERSIONS, RESPONSE_STATISTICS
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # numpy loads inside the commands (`wxops --help` stays fast)
    import numpy as np

__all__ = [
    "limits",
    "from_rao",
    "from_response",
    "barge_hit_cmd",
    "slack_sling_cmd",
    "parse_periods",
    "out_option",
]


def parse_periods(text: str | None, default: np.ndarray) -> np.ndarray:
    """``"3:13:1"`` (start:stop:step, inclusive) or ``"4,5,6"`` -> array [s]; None -> ``default``."""
    import numpy as np

    if text is None:
        return default
    try:
        if ":" in text:
            a, b, *s = (float(x) for x in text.split(":"))
            step = s[0] if s else 1.0
            if step <= 0:
                raise ValueError
            return np.arange(a, b + step * 1e-6, step)
        return np.array([float(x) for x in text.split(",") if x.strip()])
    except ValueError:
        raise click.BadParameter(
            f"{text!r}: expected start:stop:step or a comma list of periods in s"
        ) from None


out_option = click.option(
    "--out",
    type=OutputFile([".csv"]),
    default=None,
    help="Write the limiting-Hs table CSV here (readable by --limit).",
)


#: every table command's output: the CSV file and how to print the table
_table_output = apply_options([out_option, format_option])

_X_MAX = Param(
    "x_max",
    "float",
    "Response limit X_max [response unit].",
    required=True,
    lo=0,
    hi=1e6,
    lo_open=True,
)


def _duration(used_by: str) -> Param:
    """``--duration-h`` [h], the duration of a most probable maximum, for the option ``used_by``."""
    return Param(
        "duration_h",
        "float",
        f"Duration for {used_by} [h].",
        lo=0,
        hi=MAX_HOURS,
        lo_open=True,
        unit="h",
    )


def _tz(help: str) -> Param:
    """``--tz`` (``tz_text``): a Tz grid as :func:`parse_periods` reads it."""
    return Param("tz_text", "text", help, flag="--tz")


def _write_or_emit(table, out: Path | None, fmt: str, extra=None) -> None:
    from wxops.operability.limits_io import format_csv

    if out is not None:
        from wxops.files import write_file

        write_file(out, format_csv(table))
        click.echo(
            f"wrote {out} ({table.name}, {table.periods_s.size} periods"
            f"{'' if not table.directional else f', {table.directions_deg.size} directions'})",
            err=True,
        )
    data = extra if extra is not None else table.to_frame()
    if out is None or extra is not None:
        emit(data, fmt, title=table.name)


@click.group()
def limits() -> None:
    """Build limiting-Hs tables (Hs_max by Tz) from responses, lift-off and slack-sling criteria.

    \b
    Examples:
      wxops limits from-rao rao.csv --x-max 1.0 --out limit_crane.csv
      wxops limits from-response response.csv --x-max 0.75
      wxops limits barge-hit --hoist-speed 0.3 --tz 7 --probability 0.001
      wxops limits slack-sling object.toml --out limit_anchor.csv
    """


@limits.command("from-rao")
@click.argument("rao_file", type=click.Path(path_type=Path))
@param_options(
    (
        _X_MAX,
        Param(
            "statistic",
            "choice",
            "X: significant amplitude 2 sqrt(m0), most probable maximum, or sqrt(m0).",
            default="significant",
            choices=RESPONSE_STATISTICS,
            show_default=True,
        ),
        _duration("--statistic mpm"),
        _tz("Tz grid, start:stop:step or list [default 3:15:0.5]."),
        Param(
            "rao_convention",
            "choice",
            "RAO headings: wxops = waves coming from, clockwise from the bow, 0 = head seas; "
            "wamit = propagation direction anticlockwise, 180 = head seas.",
            default="wxops",
            choices=RAO_CONVENTIONS,
            show_default=True,
        ),
        Param("name", "text", "Table name [default: RAO file, statistic, limit, spectrum]."),
        Param(
            "gamma",
            "text",
            "Wave spectrum of the response: pm (default, Pierson-Moskowitz as docs/methods.md 5) "
            "or a JONSWAP gamma in [1, 7) (Tp = Tz / (Tz/Tp)(gamma), RP-H103 2.2.6.8).",
            metavar="pm|G",
        ),
    )
)
@_table_output
def from_rao(
    rao_file, x_max, statistic, duration_h, tz_text, rao_convention, name, gamma, out, fmt
):
    """Hs_max(Tz) = X_max / X(Tz)|Hs=1 from an RAO and a PM/JONSWAP spectrum (RP-H103 8.2.2).

    \b
    X is the significant response 2 sqrt(m0) (default), sqrt(m0), or the most
    probable maximum over --duration-h; m0 = integral |H(w)|^2 S(w) dw for Hs = 1 m.

    \b
    Examples:
      wxops limits from-rao data/examples/rao_heave_crane_tip.csv --x-max 1.0 --out limit_heave.csv
      wxops limits from-rao rao.csv --x-max 1.5 --statistic mpm --duration-h 3 --gamma 3.3
    """
    import numpy as np

    from wxops.operability.analyses import parse_gamma
    from wxops.operability.response import hs_max_from_rao, read_rao
    from wxops.weather.analysis import ParamError

    try:
        g = parse_gamma(gamma)
    except ParamError as exc:
        raise click.BadParameter(exc.text(lambda n: "", api=True), param_hint="--gamma") from None
    if isinstance(g, str):  # "auto"
        raise click.BadParameter("auto needs Hs; give pm or a number", param_hint="--gamma")
    rao = read_rao(rao_file, convention=rao_convention)
    table = hs_max_from_rao(
        rao,
        x_max,
        tz_s=parse_periods(tz_text, np.arange(3.0, 15.01, 0.5)),
        gamma=g,
        statistic=statistic,
        duration_h=duration_h,
        name=name,
    )
    _write_or_emit(table, out, fmt)


@limits.command("from-response")
@click.argument("response_file", type=click.Path(path_type=Path))
@param_options(
    (
        _X_MAX,
        Param(
            "convert",
            "choice",
            "Turn significant amplitudes into most probable maxima over --duration-h.",
            choices=RESPONSE_CONVERSIONS,
        ),
        _duration("--convert"),
        Param("name", "text", "Table name."),
    )
)
@_table_output
def from_response(response_file, x_max, convert, duration_h, name, out, fmt):
    """Hs_max = X_max / X|Hs=1 from a response-per-unit-Hs table (columns tz|tp[, direction_deg], x_per_hs).

    \b
    Example:
      wxops limits from-response moonpool_response.csv --x-max 0.5 --out limit_moonpool_050.csv
    """
    from wxops.operability.response import hs_max_from_response

    if not Path(response_file).is_file():
        raise InputError(f"{response_file}: response table not found")
    table = hs_max_from_response(
        response_file, x_max, convert=convert, duration_h=duration_h, name=name
    )
    _write_or_emit(table, out, fmt)


@limits.command("barge-hit")
@param_options(
    (
        Param(
            "hoist_speed",
            "float",
            "Hoisting speed U [m/s].",
            required=True,
            lo=0,
            hi=20,
            lo_open=True,
            unit="m/s",
        ),
        _tz(
            "Tz of the relative motion [s]: one value, a list or start:stop:step [default 3:13:1]."
        ),
        Param(
            "probability",
            "float",
            "Acceptable probability of a re-hit per lift.",
            default=0.001,
            lo=0,
            hi=1,
            lo_open=True,
            hi_open=True,
            show_default=True,
        ),
        Param(
            "sigma_per_hs",
            "float",
            "Std. dev. of the relative motion for Hs = 1 m [m/m]; "
            "0.25 = relative motion = wave motion.",
            default=0.25,
            lo=0,
            hi=10,
            lo_open=True,
            unit="m/m",
            show_default=True,
        ),
    )
)
@_table_output
def barge_hit_cmd(hoist_speed, tz_text, probability, sigma_per_hs, out, fmt):
    """Lift-off from a barge, RP-H103 9.5.2: tau = U Tz / sigma for P(tau) < probability, sigma_max, Hs_max.

    \b
    Example (the RP's: tau > 2.9, sigma < 0.72 m, Hs_max = 2.9 m):
      wxops limits barge-hit --hoist-speed 0.3 --tz 7 --probability 0.001 --format json
    """
    import numpy as np

    from wxops.operability.liftoff import barge_hit, barge_hit_table

    tz = parse_periods(tz_text, np.arange(3.0, 13.01, 1.0))
    rows = [
        barge_hit(hoist_speed, float(t), probability, sigma_per_hs=sigma_per_hs).as_dict()
        for t in tz
    ]
    table = barge_hit_table(hoist_speed, probability, tz, sigma_per_hs=sigma_per_hs)
    if out is not None:
        _write_or_emit(table, out, fmt, extra=rows[0] if len(rows) == 1 else rows)
    else:
        emit(rows[0] if len(rows) == 1 else rows, fmt)


@limits.command("slack-sling")
@click.argument("object_file", type=click.Path(path_type=Path))
@param_options(
    (
        _tz("Tz grid [default: the file's tz_s, else 3:13:1]."),
        Param("details", "flag", "Print the forces per stage and Tz instead of the table."),
    )
)
@_table_output
def slack_sling_cmd(object_file, tz_text, details, out, fmt):
    """Limiting Hs by Tz from the slack-sling criterion F_hyd <= 0.9 F_static_min (RP-H103 4.3-4.4).

    \b
    Example:
      wxops limits slack-sling data/examples/object_suction_anchor.toml --out limit_anchor.csv
    """
    from wxops.operability.slack_sling import load_object, slack_sling_table

    obj = load_object(object_file)
    res = slack_sling_table(obj, tz_s=parse_periods(tz_text, obj.tz_s))
    _write_or_emit(res.table, out, fmt, extra=res.details if details else None)
