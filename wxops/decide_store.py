"""Store side of decisions on forecasts: the fitted forecast errors (docs/methods.md 13).

``verify --fit-errors`` writes one row per (site, forecast dataset, variable) to the table
``forecast_errors`` of the store namespace ``"decide"`` (:data:`DECIDE_MIGRATIONS`, applied
when first used); ``simulate --decide-on synthetic --error fitted`` reads them back.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pandas as pd

from wxops.weather.errors import DataError
from wxops.weather.store import Store, register_migrations

__all__ = ["DECIDE", "DECIDE_MIGRATIONS", "decision_forecasts", "save_fit", "load_fits"]

DECIDE = "decide"

DECIDE_MIGRATIONS: list[tuple[int, str, str]] = [
    (
        1,
        "fitted forecast errors",
        """
CREATE TABLE forecast_errors (
    site       VARCHAR NOT NULL,
    dataset    VARCHAR NOT NULL,
    variable   VARCHAR NOT NULL,
    truth      VARCHAR NOT NULL,
    s0         DOUBLE NOT NULL,
    s1         DOUBLE NOT NULL,
    rho        DOUBLE NOT NULL,
    bias       DOUBLE NOT NULL,
    s0_se      DOUBLE,
    s1_se      DOUBLE,
    rho_se     DOUBLE,
    bias_se    DOUBLE,
    n_pairs    BIGINT NOT NULL,
    n_issues   BIGINT NOT NULL,
    step_h     DOUBLE NOT NULL,
    fitted_at  TIMESTAMP NOT NULL,
    PRIMARY KEY (site, dataset, variable)
);
""",
    )
]

register_migrations(DECIDE, DECIDE_MIGRATIONS)


def save_fit(
    store: Store, site: str, dataset: str, variable: str, truth: str, row: dict[str, Any]
) -> None:
    """Write (replace) the fit of ``variable`` for ``site`` and forecast ``dataset``."""
    store.require(DECIDE)
    now = pd.Timestamp.now(tz="UTC").tz_localize(None).floor("s")
    store.con.execute(
        "INSERT OR REPLACE INTO forecast_errors VALUES "
        "(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        [
            site,
            dataset,
            variable,
            truth,
            row["s0"],
            row["s1"],
            row["rho"],
            row["bias"],
            row["s0_se"],
            row["s1_se"],
            row["rho_se"],
            row["bias_se"],
            row["n_pairs"],
            row["n_issues"],
            row["step_h"],
            now,
        ],
    )


def load_fits(store: Store, site: str, dataset: str | None = None) -> pd.DataFrame:
    """The stored fits of ``site`` (one forecast ``dataset``; all when None and only one exists).

    Raises
    ------
    DataError : none stored, or several datasets and none named (their names).
    """
    store.require(DECIDE)
    df = store.con.execute(
        "SELECT * FROM forecast_errors WHERE site = ? ORDER BY dataset, variable", [site]
    ).df()
    if df.empty:
        raise DataError(
            f"site {site!r} has no fitted forecast errors: run wxops verify {site} OPERATION "
            "--truth-dataset NAME --fit-errors first (or give --error s0=..,s1=..,rho=..,bias=..)"
        )
    if dataset is not None:
        df = df[df["dataset"] == dataset]
        if df.empty:
            raise DataError(f"site {site!r} has no fitted forecast errors for dataset {dataset!r}")
    elif df["dataset"].nunique() > 1:
        raise DataError(
            f"site {site!r} has fitted errors of several forecast datasets "
            f"({', '.join(sorted(df['dataset'].unique()))}): say which, --error fitted:DATASET"
        )
    return df.reset_index(drop=True)


def decision_forecasts(
    params: dict[str, Any],
    site: str,
    store_of: Callable[[bool], Store],
    spell: Callable[[str], str],
) -> Any:
    """The forecasts a network's decisions are taken on, from the checked parameters of
    :data:`~wxops.activities.gonogo.analyses.DECIDE` (the CLI's and the API's alike).

    ``forecasts`` ``"synthetic"``: drawn from the record with ``error`` (``s0=..,s1=..`` or
    ``fitted[:DATASET]``, the errors ``verify --fit-errors`` stored) and ``member_error``;
    else the archived forecast dataset of that name. ``store_of(read_only)`` opens the store
    (only when one is read); ``spell`` names a parameter as the face does in a message.
    """
    from wxops.activities.decide import ErrorModel, SyntheticForecasts, parse_error

    if params["forecasts"] != "synthetic":
        from wxops.activities.decide.archive import ArchiveForecasts

        return ArchiveForecasts.from_store(store_of(True), site, params["forecasts"])
    text = params["error"]
    by_variable: tuple[tuple[str, Any], ...] = ()
    if text == "fitted" or text.startswith("fitted:"):
        fits = load_fits(store_of(False), site, text.partition(":")[2] or None)
        by_variable = tuple(
            (str(r["variable"]), ErrorModel(*(float(r[k]) for k in ("s0", "s1", "rho", "bias"))))
            for r in fits.to_dict(orient="records")
        )
        err = ErrorModel()
    else:
        err = parse_error(text, option=spell("error"))
    member = params["member_error"]
    return SyntheticForecasts(
        err,
        issue_every_h=params["issue_every_h"],
        members=params["members"],
        member_error=None if member is None else parse_error(member, option=spell("member_error")),
        seed=params["seed"],
        variables=tuple(v for v, _ in by_variable) if by_variable else None,
        by_variable=by_variable,
    )
