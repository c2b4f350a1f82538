"""``wxops verify ... --fit-errors``: fit the forecast error model on an archive and store it.

One option added to ``verify`` with one decorator (:func:`fit_errors_option`): with
``--fit-errors`` the command fits ``(s0, s1, rho, bias)`` of docs/methods.md 13 per limited
variable of the operation, on the forecast dataset against the truth dataset, stores them
(:mod:`wxops.decide_store`) for ``simulate --decide-on synthetic --error fitted`` and prints them.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import click

from wxops.activities.gonogo.analyses import FIT_ERRORS
from wxops.options import param_option
from wxops.weather.errors import DataError, InputError

__all__ = ["fit_errors_option"]


def fit_errors_option(f: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``--fit-errors`` to the verify command ``f``."""

    @functools.wraps(f)
    def wrapper(*args: Any, **kw: Any) -> Any:
        if not kw.pop("fit_errors"):
            return f(*args, **kw)
        return _fit(**kw)

    return param_option(FIT_ERRORS)(wrapper)


def _fit(
    *,
    site: str,
    operation: Any,
    forecast_dataset: str | None,
    truth_dataset: str,
    truth_kind: str | None,
    fmt: str,
    **rest: Any,
) -> None:
    import pandas as pd
    from click.core import ParameterSource

    from wxops.activities.decide.fit_archive import fit_archive
    from wxops.activities.gonogo.operation import load_operation
    from wxops.activities.record import step_h_of
    from wxops.activities.verify_store import truth_variables
    from wxops.context import AppContext
    from wxops.decide_store import save_fit
    from wxops.output import emit
    from wxops.weather.gaps import DIRECTIONS

    ctx = click.get_current_context()
    given = [k for k in rest if ctx.get_parameter_source(k) == ParameterSource.COMMANDLINE]
    if given:
        flags = {p.name: max(p.opts, key=len) for p in ctx.command.params}  # as typed
        given_names = ", ".join(sorted(flags[k] for k in given))
        raise click.UsageError(f"--fit-errors takes none of: {given_names}")
    app = ctx.find_object(AppContext)
    assert app is not None
    op = load_operation(operation)
    store = app.store()
    issues = store.forecast_issues(site)
    names = sorted(issues["dataset"].unique()) if not issues.empty else []
    if forecast_dataset is None:
        if len(names) != 1:
            raise InputError(
                f"--fit-errors: site {site!r} has {len(names)} forecast datasets "
                f"({', '.join(names) or 'none'}): name one with --forecast-dataset"
            )
        forecast_dataset = names[0]
    archive = store.forecast_archive(site, dataset=forecast_dataset)
    variables = [v for v in truth_variables(op) if v not in DIRECTIONS and v in archive.columns]
    if not variables:
        raise DataError(
            f"--fit-errors: forecast dataset {forecast_dataset!r} holds none of the variables "
            f"the operation limits ({', '.join(truth_variables(op))})"
        )
    truth = store.series(
        site,
        variables,
        archive["time"].min() if not archive.empty else None,
        archive["time"].max() if not archive.empty else None,
        kind=truth_kind,
        dataset=truth_dataset,
    )
    rows = []
    for v in variables:
        fit, step_f = fit_archive(archive, truth, v, step_h_of(truth))
        row = {"variable": v, **fit.as_dict(), "step_h": step_h_of(truth), "archive_step_h": step_f}
        save_fit(store, site, forecast_dataset, v, truth_dataset, row)
        rows.append(row)
    out = pd.DataFrame(rows)
    doc = {"site": site, "dataset": forecast_dataset, "truth": truth_dataset,
           "fits": out.to_dict(orient="records")}  # fmt: skip
    emit(
        doc if fmt == "json" else out,
        fmt,
        title=f"forecast errors of {forecast_dataset!r} against {truth_dataset!r} at {site} "
        "(ln(forecast/truth); rho per step of the truth record), stored",
    )
