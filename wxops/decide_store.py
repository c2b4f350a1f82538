"""Store side of decisions on forecasts: the fitted forecast errors (docs/methods.md 13).

``verify --fit-errors`` writes one row per (site, forecast dataset, variable) to the table
``forecast_errors`` of the store namespace ``"decide"`` (:data:`DECIDE_MIGRATIONS`, applied
when first used); ``simulate --decide-on synthetic --error fitted`` reads them back.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from wxops.weather.errors import DataError
from wxops.weather.store import Store, register_migrations

__all__ = ["DECIDE", "DECIDE_MIGRATIONS", "save_fit", "load_fits"]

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
