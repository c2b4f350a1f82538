"""What the operability commands share: the ``--gamma`` spectrum, the scatter bins, the dataset.

One option = one definition: ``scatter`` and ``operability`` (and, through
:func:`wxops.options.options_of`, ``wxops grid operability``) take these; ``limits from-rao``
parses its own ``--gamma`` with :func:`parse_gamma`. :mod:`wxops.commands.operability`
re-exports the public names.
"""

from __future__ import annotations

import click

from wxops.context import AppContext
from wxops.params import HS_STEP_MIN_M, T_STEP_MIN_S, Float

__all__ = ["parse_gamma", "gamma_option", "bin_options", "site_options", "_series"]


def parse_gamma(text: str | None):
    """``pm``/None -> None (Pierson-Moskowitz), ``auto`` -> default rule, else a number."""
    if text is None or text.lower() in ("pm", "1", "1.0"):
        return None
    if text.lower() == "auto":
        return "auto"
    try:
        g = float(text)
    except ValueError:
        raise click.BadParameter(f"{text!r}: pm, auto or a number", param_hint="--gamma") from None
    if not 1.0 <= g < 7.0:
        raise click.BadParameter("gamma must be in [1, 7) (RP-H103 2.2.6.8)", param_hint="--gamma")
    return g


gamma_option = click.option(
    "--gamma",
    default=None,
    metavar="pm|auto|G",
    help="Spectrum for period conversions: pm (default, Tp = 1.4049 Tz), a JONSWAP gamma, or auto "
    "(the RP-H103 2.2.6.9 default rule).",
)


#: the scatter diagram's bins, one definition for `scatter` and `operability` (and the grid's)
bin_options = [
    click.option(
        "--hs-step",
        type=Float(HS_STEP_MIN_M, 20, unit="m"),
        default=0.5,
        show_default=True,
        help=f"Scatter Hs bin width [m] ({HS_STEP_MIN_M:g} .. 20).",
    ),
    click.option(
        "--t-step",
        type=Float(T_STEP_MIN_S, 60, unit="s"),
        default=1.0,
        show_default=True,
        help=f"Scatter period bin width [s] ({T_STEP_MIN_S:g} .. 60).",
    ),
]


site_options = [
    click.option(
        "--kind",
        default=None,
        help="Dataset kind (hindcast, measured, ...) when the site has several.",
    ),
    click.option("--dataset", default=None, help="Dataset name when the site has several."),
]


def _series(app: AppContext, site: str, kind: str | None, dataset: str | None):
    return app.store(read_only=True).series(site, kind=kind, dataset=dataset)
