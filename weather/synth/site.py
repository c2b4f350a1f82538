"""A site's synthetic records end to end: fit and store a model, run it, check a run
(docs/methods.md 14). What ``wxops synth fit|run|check`` and ``Site.synth_*`` call."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.gaps import fill_frame_gaps
from wxops.weather.store import Store
from wxops.weather.synth.check import CheckResult, check_blocks
from wxops.weather.synth.model import SynthModel, fit_model
from wxops.weather.synth.storage import (
    RunReport,
    load_model,
    read_blocks,
    run_synthetic,
    save_model,
    synthetic_run,
)

__all__ = ["fit_site", "run_site", "check_site", "fit_summary"]


def fit_site(
    store: Store,
    site: str,
    *,
    variables: Sequence[str] | None = None,
    order_max: int = 24,
    order: int | None = None,
    dataset: str | None = None,
    kind: str | None = None,
    max_gap_h: float = 6.0,
) -> tuple[int, SynthModel]:
    """Fit the model on a site's record and store it with the site; ``(model_id, model)``."""
    ds = store.resolve_dataset(site, kind=kind, dataset=dataset)
    frame = store.series(site, kind=ds["kind"], dataset=ds["name"])
    model = fit_model(frame, variables, order_max=order_max, order=order, max_gap_h=max_gap_h)
    model.fit["dataset_id"] = int(ds["dataset_id"])
    return save_model(store, site, model, int(ds["dataset_id"])), model


def fit_summary(model_id: int, model: SynthModel) -> dict[str, Any]:
    """The facts ``synth fit`` reports: model, record, order, equations, stretches, BIC."""
    f = model.fit
    return {
        "model_id": model_id,
        "site": model.record.get("site"),
        "dataset": model.record.get("dataset"),
        "record_start": model.record.get("start"),
        "record_end": model.record.get("end"),
        "record_years": round(float(model.record.get("years", float("nan"))), 2),
        "step_h": model.step_h,
        "variables": model.variables,
        "columns": model.columns,
        "order": model.var.order,
        "order_max": f.get("order_max"),
        "order_by": f.get("order_by"),
        "stretches": f.get("stretches"),
        "equations": model.var.nobs,
        "missing_steps": f.get("missing_steps"),
        "fourier_orders": f.get("fourier_orders"),
        "stable": f.get("stable"),
        "steepness_period": (model.steepness or {}).get("period"),
        "largest_root": float(np.abs(np.linalg.eigvals(model.var.companion())).max()),
        "bic": f.get("bic"),
    }


def run_site(
    store: Store,
    site: str,
    *,
    years: int,
    seed: int,
    dataset: str,
    model_id: int | None = None,
    residuals: str = "gaussian",
) -> RunReport:
    """:func:`wxops.weather.synth.storage.run_synthetic`."""
    return run_synthetic(
        store, site, years=years, seed=seed, dataset=dataset, model_id=model_id, residuals=residuals
    )


def check_site(store: Store, site: str, dataset: str) -> CheckResult:
    """The Monte Carlo check of a site's synthetic dataset against the record its model was
    fitted on (docs/methods.md 14)."""
    run = synthetic_run(store, site, dataset)
    model_id, model = load_model(store, site, int(run["model_id"]))
    rec = store.series(site, dataset=model.record["dataset"], kind=model.record.get("kind"))
    filled = fill_frame_gaps(rec, model.variables, model.step_h, model.fit.get("max_gap_h", 6.0))
    real = {v: filled[v].to_numpy(dtype=float) for v in model.variables}
    times = pd.DatetimeIndex(filled.index).tz_convert("UTC").tz_localize(None).to_numpy()
    chunks = read_blocks(
        store, int(run["dataset_id"]), model.variables, block_steps=int(run["block_steps"])
    )
    res = check_blocks(real, times, chunks, model.variables, step_h=model.step_h)
    res.meta = {
        "site": site,
        "dataset": dataset,
        "model_id": model_id,
        "seed": int(run["seed"]),
        "years": int(run["years"]),
        "record": model.record.get("dataset"),
        "record_years": round(float(model.record.get("years", float("nan"))), 2),
    }
    return res
