"""Monte Carlo forecast uncertainty: the record plus random error on Hs (RP-H103 8.5.3.6).

"Uncertainty in forecast simulations can be accounted for by introducing a
random error (and/or bias) in a real environmental record" (8.5.3.6). Each
realisation adds independent ``N(bias, sd)`` errors [m] to every step's ``hs``
(after the short gaps are filled; missing steps stay missing; negative values
are clipped to 0), simulates the whole network on it, and the spread across
realisations of each period's statistics is reported.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.aggregate import summarise
from wxops.activities.masks import StepMasks
from wxops.activities.network import Network
from wxops.activities.plan import AlphaSource
from wxops.activities.record import record_frame
from wxops.activities.simulate import simulate
from wxops.weather.errors import DataError, InputError

__all__ = ["PerturbSpec", "parse_perturb", "perturbed_spread", "MAX_REALISATIONS"]

#: the most Monte Carlo realisations one run may ask for (each is a whole simulation)
MAX_REALISATIONS = 10_000


@dataclass(frozen=True)
class PerturbSpec:
    """``sd_m`` and ``bias_m`` of the Hs error [m], ``n`` realisations, ``seed``."""

    sd_m: float = 0.2
    bias_m: float = 0.0
    n: int = 100
    seed: int | None = None


def parse_perturb(text: str) -> PerturbSpec:
    """``"sd=0.2,bias=0.1,n=100,seed=1"`` -> :class:`PerturbSpec` (any subset, defaults otherwise)."""
    vals: dict[str, Any] = {}  # float per key; n and seed int
    for part in text.split(","):
        if not part.strip():
            continue
        key, eq, val = part.partition("=")
        key = key.strip().lower()
        if not eq or key not in ("sd", "bias", "n", "seed"):
            raise InputError(
                f"--perturb {text!r}: {part.strip()!r} is not one of sd=M, bias=M, n=N, seed=S"
            )
        try:
            vals[key] = int(val) if key in ("n", "seed") else float(val)
        except ValueError as exc:
            raise InputError(
                f"--perturb {text!r}: {key} must be a number (got {val.strip()!r})"
            ) from exc
    spec = PerturbSpec(
        sd_m=float(vals.get("sd", 0.2)),
        bias_m=float(vals.get("bias", 0.0)),
        n=int(vals.get("n", 100)),
        seed=vals.get("seed"),
    )
    if spec.sd_m < 0 or not np.isfinite(spec.sd_m) or spec.n < 1 or not np.isfinite(spec.bias_m):
        raise InputError(
            f"--perturb {text!r}: sd must be a finite number >= 0, bias finite and n >= 1"
        )
    if spec.n > MAX_REALISATIONS:
        raise InputError(
            f"--perturb {text!r}: n = {spec.n:,} realisations is more than the "
            f"{MAX_REALISATIONS:,} allowed (MAX_REALISATIONS)"
        )
    return spec


def _uses_hs(key: tuple) -> bool:
    c = key[0]  # (weather condition, calendar): see PlanStep.key; ("permitted", calendar)
    return c is not None and c != "permitted" and "hs" in c.variables


def perturbed_spread(
    series: pd.DataFrame,
    network: Network,
    spec: PerturbSpec,
    *,
    starts: pd.DatetimeIndex | None = None,
    by: str = "month",
    alpha: float | AlphaSource | None = None,
    max_gap_h: float = 6.0,
    standard: str | None = None,
    gaps: str = "censor",
    progress: Callable[[Iterable[int]], Iterable[int]] | None = None,
) -> pd.DataFrame:
    """Spread of the per-period statistics over ``spec.n`` perturbed realisations.

    Returns one row per period: ``n_realisations`` and, for ``p50_h``,
    ``p90_h`` and ``wow_p50_h``, the P10/P50/P90 across realisations
    (``p50_h_p10``, ``p50_h_p50``, ``p50_h_p90``, ...) [h], plus
    ``censored_mean``, the mean number of censored starts per realisation.
    ``progress`` wraps the realisation loop (e.g. ``tqdm``); ``alpha``,
    ``standard`` and ``gaps`` as in :func:`wxops.activities.simulate.simulate`.
    """
    if "hs" not in network.variables():
        raise DataError(f"--perturb adds error to hs, but network {network.name!r} has no hs limit")
    frame = record_frame(series, network, max_gap_h=max_gap_h)
    hs = frame["hs"].to_numpy(dtype=float)
    rng = np.random.default_rng(spec.seed)
    cache: dict[tuple, StepMasks] = {}
    stats = []
    loop: Iterable[int] = range(spec.n)
    if progress is not None:
        loop = progress(loop)
    for k in loop:
        f = frame.copy()
        f["hs"] = np.maximum(hs + rng.normal(spec.bias_m, spec.sd_m, hs.size), 0.0)
        for c in [c for c in cache if _uses_hs(c)]:
            del cache[c]  # masks of hs-free criteria carry over between realisations
        try:
            res = simulate(
                series,
                network,
                starts=starts,
                alpha=alpha,
                frame=f,
                mask_cache=cache,
                standard=standard,
                gaps=gaps,
            )
        except DataError:
            continue  # every start censored in this realisation: it adds no statistic
        s = summarise(res, by=by)
        s["realisation"] = k
        s["n_censored_total"] = res.n_censored
        stats.append(s)
    if not stats:
        raise DataError("no perturbed realisation has a start that completes")
    allr = pd.concat(stats, ignore_index=True)
    rows = []
    for period, g in allr.groupby("period", sort=False):
        row: dict[str, float | int | str] = {
            "period": str(period),
            "n_realisations": int(g["p50_h"].notna().sum()),
        }
        for col in ("p50_h", "p90_h", "wow_p50_h"):
            v = g[col].dropna().to_numpy()
            q = np.percentile(v, [10, 50, 90]) if v.size else [np.nan] * 3
            row.update(
                {f"{col}_p10": float(q[0]), f"{col}_p50": float(q[1]), f"{col}_p90": float(q[2])}
            )
        row["censored_mean"] = float(g["n_censored"].mean())
        rows.append(row)
    return pd.DataFrame(rows)
