"""Decision verification on what the store holds: the forecast archive and the truth, then :func:`verify`.

One function shared by ``wxops verify`` and the report's verification section, so
both replay the same issues against the same truth (docs/methods.md 11).
"""

from __future__ import annotations

from wxops.activities.operation_model import Operation
from wxops.activities.verify import Verification, verify
from wxops.weather.errors import DataError
from wxops.weather.store import Store

__all__ = ["truth_variables", "verify_from_store"]


def truth_variables(op: Operation) -> list[str]:
    """Variables the truth must carry: the limited parameters, plus a limiting-Hs table's period (and direction)."""
    out = list(op.parameters())
    for s in op.steps:
        for lim in s.limits:
            if lim.table is not None:
                out += [
                    v
                    for v in (
                        lim.table.period_variable,
                        "wave_dir" if lim.table.directional else None,
                    )
                    if v and v not in out
                ]
    return out


def verify_from_store(
    store: Store,
    site: str,
    op: Operation,
    *,
    truth_dataset: str,
    forecast_dataset: str | None = None,
    truth_kind: str | None = None,
    rule: str | None = None,
    alpha_grid: tuple[float, ...] | None = None,
    p_grid: tuple[float, ...] | None = None,
    p_accept: float | None = None,
) -> Verification:
    """Replay every archived issue of ``site`` (``forecast_dataset``, default every forecast) against the
    ``truth_dataset`` over the archive's span; the keywords after it are :func:`wxops.activities.verify.verify`'s.

    Raises
    ------
    DataError : no archived forecast (in that dataset), or no such truth dataset.
    """
    archive = store.forecast_archive(site, variables=None, dataset=forecast_dataset)
    if archive.empty:
        raise DataError(
            f"site {site!r} has no archived forecasts"
            + (f" in dataset {forecast_dataset!r}" if forecast_dataset else "")
        )
    truth = store.series(
        site,
        truth_variables(op),
        archive["time"].min(),
        archive["time"].max(),
        kind=truth_kind,
        dataset=truth_dataset,
    )
    return verify(
        op, archive, truth, rule=rule, alpha_grid=alpha_grid, p_grid=p_grid, p_accept=p_accept
    )
