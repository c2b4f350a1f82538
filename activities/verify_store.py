"""Decision verification on what the store holds: the forecast archive and the truth, then :func:`verify`.

One function shared by ``wxops verify`` and the report's verification section, so
both replay the same issues against the same truth (docs/methods.md 11). The archive is
one forecast dataset: the one named (the command's, else the operation's
``forecast_dataset``), else the site's only one; several are refused with their names
(a verification never mixes providers on a silent choice).
"""

from __future__ import annotations

from wxops.activities.gonogo.model import Operation
from wxops.activities.gonogo.store import describe_dataset
from wxops.activities.verify import Verification, verify
from wxops.weather.errors import DataError
from wxops.weather.store import Store

__all__ = ["archive_dataset", "truth_variables", "verify_from_store"]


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


def archive_dataset(
    store: Store, site: str, dataset: str | None, *, name_with: str = "--forecast-dataset"
) -> str:
    """The forecast dataset to verify (module docstring): ``dataset`` (it must exist), else the
    site's only forecast dataset; several are refused with their names (``name_with``: how the
    caller names one)."""
    issues = store.forecast_issues(site)
    if issues.empty:
        raise DataError(f"site {site!r} has no archived forecasts")
    names = sorted(issues["dataset"].unique())
    if dataset is not None:
        if dataset not in names:
            raise DataError(
                f"site {site!r} has no archived forecasts in dataset {dataset!r} (it has: "
                f"{', '.join(repr(n) for n in names)})"
            )
        return dataset
    if len(names) > 1:
        latest = issues.sort_values("issued").groupby("dataset", as_index=False).last()
        which = ", ".join(describe_dataset(r) for r in latest.sort_values("dataset").itertuples())
        raise DataError(
            f"site {site!r} holds {len(names)} forecast datasets: {which}; name one with "
            f"{name_with} (or forecast_dataset in the operation file): a verification never "
            "mixes forecasts on a silent choice"
        )
    return str(names[0])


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
    max_gap_h: float = 6.0,
    name_with: str = "--forecast-dataset",
) -> Verification:
    """Replay every archived issue of ``site`` (``forecast_dataset``, else the operation's, else the
    site's only one: :func:`archive_dataset`) against the ``truth_dataset`` over the archive's span;
    the keywords after it are :func:`wxops.activities.verify.verify`'s.

    Raises
    ------
    DataError : no archived forecast (in that dataset), several forecast datasets and none
        named, or no such truth dataset.
    """
    forecast_dataset = archive_dataset(
        store, site, forecast_dataset or op.forecast_dataset, name_with=name_with
    )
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
        op,
        archive,
        truth,
        rule=rule,
        alpha_grid=alpha_grid,
        p_grid=p_grid,
        p_accept=p_accept,
        max_gap_h=max_gap_h,
        dataset=forecast_dataset,
    )
