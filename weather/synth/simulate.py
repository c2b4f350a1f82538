"""Simulating a synthetic record from a fitted model, block by block (docs/methods.md 14).

The VAR runs on the scores (:class:`~wxops.weather.synth.var.VarSimulator`, its state carried
across blocks, so the record is one continuous realisation); each block is transformed back to
values on its own days of year, clipped into the variables' ranges and held to the record's
steepness limit. One ``numpy.random.Generator`` seeded once draws every innovation in order, so
the same seed gives the same record, value for value, whatever the block length.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from wxops.weather.choices import SYNTH_RESIDUALS
from wxops.weather.errors import InputError
from wxops.weather.gaps import DIRECTIONS
from wxops.weather.synth.model import SynthModel, day_of_year
from wxops.weather.synth.var import VarSimulator

__all__ = ["SyntheticBlock", "simulate_blocks", "synthetic_axis", "ROUNDING", "RESIDUALS"]

#: how innovations are drawn: resampled fit residuals, or Gaussian with the fit's covariance
RESIDUALS = SYNTH_RESIDUALS
#: decimals the stored values are rounded to (the precision of the records wxops reads)
ROUNDING = {"hs": 3, "wind_speed": 3, "wave_dir": 2, "wind_dir": 2, "current_dir": 2}
_DEFAULT_DECIMALS = 3
#: the first synthetic year: the earliest whole year pandas' nanosecond calendar holds, so that
#: up to 584 synthetic years read back as a pandas series
FIRST_YEAR = 1678
#: innovations drawn per block [steps] (memory: about 100 bytes per step and VAR mode)
BLOCK_STEPS = 200_000


@dataclass(frozen=True)
class SyntheticBlock:
    """A block of a synthetic record: times (``datetime64[us]``, UTC) and values per variable."""

    time: np.ndarray
    values: dict[str, np.ndarray]


def synthetic_axis(model: SynthModel, years: int) -> tuple[np.datetime64, int]:
    """The first time and the number of steps of ``years`` synthetic years.

    The record starts on the model's record's own month, day and hour in :data:`FIRST_YEAR`; it
    holds every step up to the same time of year ``years`` later.
    """
    if years < 1:
        raise InputError(f"--years {years}: at least 1")
    rec = np.datetime64(str(model.record["start"]).rstrip("Z"), "s")
    y0 = rec.astype("datetime64[Y]")
    offset = rec - y0.astype("datetime64[s]")
    start = np.datetime64(str(FIRST_YEAR), "Y").astype("datetime64[s]") + offset
    end = (np.datetime64(str(FIRST_YEAR), "Y") + years).astype("datetime64[s]") + offset
    step_s = int(round(model.step_h * 3600))
    n = int((end - start).astype(np.int64) // step_s)
    return start.astype("datetime64[us]"), n


def simulate_blocks(
    model: SynthModel,
    years: int,
    seed: int,
    *,
    residuals: str = "gaussian",
    block_steps: int = BLOCK_STEPS,
) -> Iterator[SyntheticBlock]:
    """The synthetic record of ``years`` years, in blocks of at most ``block_steps`` steps.

    A burn-in of ``max(1000, 50 p)`` steps from the process mean is discarded first.
    """
    if residuals not in RESIDUALS:
        raise InputError(f"--residuals {residuals!r}: one of {', '.join(RESIDUALS)}")
    if residuals == "resample" and model.var.residuals.shape[0] == 0:
        raise InputError("--residuals resample: the stored model keeps no residuals")
    start, n = synthetic_axis(model, years)
    step_us = np.int64(round(model.step_h * 3600e6))
    rng = np.random.default_rng(seed)
    sim = VarSimulator(model.var)
    chol = np.linalg.cholesky(model.var.sigma)
    resid = model.var.residuals - model.var.residuals.mean(axis=0)

    def innovations(m: int) -> np.ndarray:
        if residuals == "gaussian":
            return rng.standard_normal((m, model.var.k)) @ chol.T
        return resid[rng.integers(0, resid.shape[0], m)]

    sim.run(innovations(max(1000, 50 * model.var.order)))  # burn-in
    done = 0
    while done < n:
        m = min(block_steps, n - done)
        z = sim.run(innovations(m))
        t = start + (np.arange(done, done + m, dtype=np.int64) * step_us).astype("timedelta64[us]")
        vals = model.values(z, day_of_year(t))
        out = {v: np.round(x, ROUNDING.get(v, _DEFAULT_DECIMALS)) for v, x in vals.items()}
        for v in out:
            if v in DIRECTIONS:  # 359.999 rounds to 360.00: back into [0, 360)
                out[v] = out[v] % 360.0
        yield SyntheticBlock(t, out)
        done += m
