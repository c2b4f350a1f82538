"""Operability and downtime of limiting-Hs criteria, from the series and from the scatter diagram.

docs/methods.md 5 / RP-H103 8.2.2 guidance, Tables 8-1 and 8-2. A *criterion* is one
limit table, or several combined as the most restrictive (all must hold).

Series method
    A step is operable when ``hs < hs_max(period, direction)``
    (:func:`wxops.operability.limits.table_workable`) and every :class:`~wxops.weather.criteria.Limit`
    of the criterion holds (``x < max``, ``x >= min``, e.g. a wind limit,
    docs/methods.md 1.4). Steps with a missing ``hs``, period, (directional criterion)
    direction or limited variable are left out; operability = operable steps /
    valid steps; downtime = 1 - operability.
Scatter method
    The same valid steps are binned (cells ``[h0, h1) x [t0, t1)``, default
    0.5 m x 1 s, in the series' own period, no conversion of the data), and a
    whole cell counts as operable or not:
    ``cell="centre"`` (default): operable when the cell centre Hs is below
    ``hs_max`` at the centre period; ``cell="conservative"``: operable only
    when the whole cell lies below the curve (``h1 <= min hs_max`` over
    ``[t0, t1]``). Directional tables use their own sectors (nearest) as the
    direction bins.
Binning error
    Only cells the limit curve crosses can be misjudged: cells wholly below
    are operable for every step in them and cells wholly above for none. Their
    probability mass (``binning_bound``) therefore bounds
    ``|scatter - series|`` (exact for fixed-gamma conversions and nearest
    sectors; with ``gamma="auto"`` or interpolated directions it is not computed).
    A criterion with a :class:`~wxops.weather.criteria.Limit` (wind, current, ...) is not a curve
    in the Hs x period plane: its scatter rows are NaN with a note saying so.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from wxops.operability.limits import (
    GammaArg,
    LimitTable,
    conversion_factor,
    frame_period,
    relative_direction,
    workable_with_note,
)
from wxops.operability.scatter import bin_index, default_edges, group_codes
from wxops.weather.choices import OPERABILITY_METHODS, SCATTER_CELLS, check_choice
from wxops.weather.criteria import Limit, limits_from_keys
from wxops.weather.errors import ConfigError, DataError, InputError

__all__ = [
    "parse_limit",
    "limit_holds",
    "criterion_name",
    "operability_series",
    "operability_scatter",
    "operability",
    "table_8_2",
]


def parse_limit(text: str) -> Limit:
    """``"wind_speed_max=15"`` -> the limit ``wind_speed < 15`` (docs/methods.md 1.4: ``_max`` strict, ``_min``
    inclusive), through the one key parser :func:`wxops.weather.criteria.limits_from_keys`.

    For limits that are not limiting-Hs curves, such as a crane's wind limit [m/s]; combined with
    tables, all must hold.
    """
    key, sep, value = text.partition("=")
    try:
        number = float(value) if sep else None
    except ValueError:
        raise InputError(f"limit {text!r}: {value.strip()!r} is not a number") from None
    if number is None:
        raise InputError(
            f"limit {text!r}: not a limit table file nor <variable>_max=VALUE / "
            f"<variable>_min=VALUE"
        )
    limits, problems = limits_from_keys({key.strip(): number})
    if problems:
        raise InputError(f"limit {text!r}: not a limit table file, and {problems[0][1]}")
    return limits[0]


def limit_holds(lim: Limit, frame: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """``(operable, valid)`` per step of one limit; a missing value is not valid (left out)."""
    if lim.variable not in frame.columns:
        raise DataError(
            f"limit {str(lim)!r} needs {lim.variable!r}; the series has "
            f"{sorted(map(str, frame.columns))}"
        )
    x = frame[lim.variable].to_numpy(dtype=float)
    with np.errstate(invalid="ignore"):
        ok = lim.holds({lim.variable: x})
    return ok, np.isfinite(x)


Item = LimitTable | Limit
Criterion = Item | Sequence[Item]


def _items(c: Criterion) -> list[Item]:
    return [c] if isinstance(c, (LimitTable, Limit)) else list(c)


def _tables(c: Criterion) -> list[LimitTable]:
    return [t for t in _items(c) if isinstance(t, LimitTable)]


def _scalars(c: Criterion) -> list[Limit]:
    return [t for t in _items(c) if isinstance(t, Limit)]


def criterion_name(c: Criterion) -> str:
    """``table.name``, or the names joined by ``" & "`` for a combined criterion."""
    return " & ".join(t.name if isinstance(t, LimitTable) else str(t) for t in _items(c))


def _valid_mask(frame: pd.DataFrame, tables: list[LimitTable], heading_deg, gamma) -> np.ndarray:
    valid = np.isfinite(frame["hs"].to_numpy(dtype=float))
    for t in tables:
        valid &= np.isfinite(frame_period(frame, t.period_variable, gamma=gamma)[0])
        if t.directional:
            if "wave_dir" not in frame.columns:
                raise DataError(
                    f"limit table {t.name!r} is directional but the series has no 'wave_dir'"
                )
            valid &= np.isfinite(frame["wave_dir"].to_numpy(dtype=float))
    return valid


def _rows(name, labels, ops, ns, method, note, step_h, extra=None) -> list[dict]:
    rows = []
    for k, (lab, op, n) in enumerate(zip(labels, ops, ns)):
        r = {
            "limit": name,
            "period": lab,
            "method": method,
            "operability": float(op) if n else float("nan"),
            "downtime": 1.0 - float(op) if n else float("nan"),
            "n_steps": int(n),
            "hours": float(n) * step_h if step_h else float("nan"),
            "note": note or "",
        }
        if extra:
            r.update({key: v[k] for key, v in extra.items()})
        rows.append(r)
    return rows


def operability_series(
    frame: pd.DataFrame,
    limits: Sequence[Criterion],
    *,
    by: str = "month",
    heading_deg: float | None = None,
    gamma: GammaArg = None,
) -> pd.DataFrame:
    """Operability per criterion and group directly from the series (vectorised).

    Returns a long DataFrame: ``limit, period, method="series", operability,
    downtime`` (fractions 0-1), ``n_steps`` (valid steps), ``hours``, ``note``.
    ``period`` is the group label (``Jan``.. / ``all``, see
    :func:`wxops.operability.scatter.group_codes`); unless ``by="all"`` a last row
    ``all`` gives the whole record.
    """
    if not limits:
        raise ConfigError("no limit table given")
    codes, labels = group_codes(frame.index, by)
    out_labels = labels if by == "all" else labels + ["all"]
    step_h = frame.attrs.get("step_h")
    rows: list[dict] = []
    for c in limits:
        tables = _tables(c)
        if tables:
            ok, notes = workable_with_note(tables, frame, heading_deg=heading_deg, gamma=gamma)
            valid = _valid_mask(frame, tables, heading_deg, gamma)
        else:
            ok, notes, valid = np.ones(len(frame), dtype=bool), [], np.ones(len(frame), dtype=bool)
        for lim in _scalars(c):
            s_ok, s_valid = limit_holds(lim, frame)
            ok, valid = ok & s_ok, valid & s_valid
        ng = len(labels)
        n = np.bincount(codes[valid], minlength=ng)
        k = np.bincount(codes[valid], weights=ok[valid], minlength=ng)
        if by != "all":
            n, k = np.append(n, n.sum()), np.append(k, k.sum())
        ops, ns = np.divide(k, n, out=np.zeros(n.size), where=n > 0), n
        rows += _rows(criterion_name(c), out_labels, ops, ns, "series", "; ".join(notes), step_h)
    return pd.DataFrame(rows)


def _scatter_period(frame: pd.DataFrame, tables: list[LimitTable]) -> str:
    pv = {t.period_variable for t in tables}
    if len(pv) == 1 and (p := next(iter(pv))) in frame.columns:
        return p
    for q in ("tz", "tp", "tm01"):
        if q in frame.columns:
            return q
    raise DataError(
        f"the series has no wave period (tz, tp or tm01): {sorted(map(str, frame.columns))}"
    )


def _segment_extreme(
    grid: np.ndarray, vals: np.ndarray, a: np.ndarray, b: np.ndarray, fn
) -> np.ndarray:
    """``fn`` (np.minimum / np.maximum) of ``vals[..., a_j..b_j]`` inclusive, for each column j."""
    red = fn.reduceat(vals, a, axis=-1)[..., : a.size] if a.size else vals[..., :0]
    return fn(red, vals[..., b]) if a.size else red


def _cell_operable(tables, sp, te, he, dirs_idx, gamma, cell):
    """Per (sector, hs bin, t bin): operable flag and 'ambiguous' flag (curve crosses the cell)."""
    tc = 0.5 * (te[:-1] + te[1:])
    hc = 0.5 * (he[:-1] + he[1:])
    n_s = dirs_idx if dirs_idx else 1
    grid_parts = [te, tc]
    factors = []
    for t in tables:
        f = conversion_factor(t.period_variable, sp, None if gamma is None else float(gamma))
        factors.append(f)
        grid_parts.append(t.periods_s / f)
    grid = np.unique(np.concatenate(grid_parts))
    grid = grid[(grid >= te[0]) & (grid <= te[-1])]
    a, b = np.searchsorted(grid, te[:-1]), np.searchsorted(grid, te[1:])
    centre = np.full((n_s, tc.size), np.inf)
    lo = np.full((n_s, tc.size), np.inf)
    hi = np.full((n_s, tc.size), np.inf)
    for t, f in zip(tables, factors):
        rows_c = np.nan_to_num(t.hs_max_by_period(tc * f), nan=-np.inf)
        rows_g = np.nan_to_num(t.hs_max_by_period(grid * f), nan=-np.inf)
        if t.directional:
            rows_c, rows_g = rows_c[:n_s], rows_g[:n_s]
        centre = np.minimum(centre, rows_c)
        lo = np.minimum(lo, _segment_extreme(grid, rows_g, a, b, np.minimum))
        hi = np.minimum(
            hi, _segment_extreme(grid, rows_g, a, b, np.maximum)
        )  # >= sup of the minimum
    sure_ok = he[1:][None, :, None] <= lo[:, None, :]
    sure_not = he[:-1][None, :, None] >= hi[:, None, :]
    if cell == "centre":
        op = hc[None, :, None] < centre[:, None, :]
    else:
        op = sure_ok
    return op, ~(sure_ok | sure_not)


def operability_scatter(
    frame: pd.DataFrame,
    limits: Sequence[Criterion],
    *,
    by: str = "month",
    hs_step: float = 0.5,
    t_step: float = 1.0,
    cell: str = "centre",
    heading_deg: float | None = None,
    gamma: GammaArg = None,
) -> pd.DataFrame:
    """Operability per criterion and group from the scatter diagram of the same valid steps.

    Same columns as :func:`operability_series` with ``method="scatter"``,
    plus ``binning_bound`` (probability mass of the cells the curve crosses,
    the bound on ``|scatter - series|``) and ``cell`` (the convention).
    """
    check_choice("cell", cell, SCATTER_CELLS)
    if not limits:
        raise ConfigError("no limit table given")
    codes, labels = group_codes(frame.index, by)
    step_h = frame.attrs.get("step_h")
    hs = frame["hs"].to_numpy(dtype=float)
    ng = len(labels)
    binned: dict[str, tuple] = {}  # period -> (values, hs edges, t edges, i, j)
    counted: dict[tuple, tuple] = {}  # (period, directional table) -> (counts, sector count)
    rows: list[dict] = []
    for c in limits:
        tables = _tables(c)
        if _scalars(c) or not tables:
            rows += _not_a_curve(c, labels, by, cell, step_h)
            continue
        directional = [t for t in tables if t.directional]
        if len(directional) > 1:
            raise DataError(
                f"{criterion_name(c)}: the scatter method takes at most one directional "
                "table per criterion; use the series method"
            )
        sp = _scatter_period(frame, tables)
        if sp not in binned:
            tv = frame[sp].to_numpy(dtype=float)
            fin = np.isfinite(hs) & np.isfinite(tv)
            he = default_edges(hs[fin], hs_step, start=0.0)
            te = default_edges(tv[fin], t_step)
            binned[sp] = (tv, he, te, bin_index(hs, he), bin_index(tv, te))
        tvals, he, te, i, j = binned[sp]
        d = directional[0] if directional else None
        key = (sp, frozenset(t.period_variable for t in tables), id(d) if d is not None else None)
        if key not in counted:
            valid = (
                _valid_mask(frame, tables, heading_deg, gamma)
                & np.isfinite(tvals)
                & (i >= 0)
                & (j >= 0)
            )
            n_s, sec = 1, np.zeros(hs.shape, dtype=np.int64)
            # d came from ``directional``: its directions are set whenever d is
            if d is not None and (dirs := d.directions_deg) is not None:
                rel = relative_direction(frame["wave_dir"].to_numpy(dtype=float), heading_deg)
                if d.symmetric:
                    rel = np.where(rel > 180.0, 360.0 - rel, rel)
                dist = np.abs((rel[None, :] - dirs[:, None] + 180.0) % 360.0 - 180.0)
                sec = np.argmin(np.nan_to_num(dist, nan=0.0), axis=0)
                n_s = dirs.size
            nh, nt = he.size - 1, te.size - 1
            flat = ((codes * n_s + sec) * nh + i) * nt + j
            counts = np.bincount(flat[valid], minlength=ng * n_s * nh * nt).reshape(ng, n_s, nh, nt)
            counted[key] = (counts, n_s)
        counts, n_s = counted[key]
        # criteria sharing the key have the same valid steps: validity depends only on hs, the
        # periods the tables need (each from its column or converted from a fixed source) and direction.
        notes = sorted(
            {n for t in tables if (n := frame_period(frame, t.period_variable, gamma=gamma)[1])}
        )
        op, amb = _cell_operable(tables, sp, te, he, n_s if d is not None else 0, gamma, cell)
        per = [counts] if by == "all" else [counts, counts.sum(axis=0, keepdims=True)]
        ops, ns, bounds = [], [], []
        for cts in per:
            n = cts.sum(axis=(1, 2, 3))
            good = (cts * op[None]).sum(axis=(1, 2, 3))
            amb_n = (cts * amb[None]).sum(axis=(1, 2, 3))
            ops.extend(np.divide(good, n, out=np.zeros(n.size), where=n > 0))
            bounds.extend(np.divide(amb_n, n, out=np.zeros(n.size), where=n > 0))
            ns.extend(n)
        exact = gamma != "auto" and all(t.direction_method == "nearest" for t in directional)
        extra = {
            "binning_bound": [float(b) if exact else float("nan") for b in bounds],
            "cell": [cell] * len(ops),
        }
        out_labels = labels if by == "all" else labels + ["all"]
        rows += _rows(
            criterion_name(c), out_labels, ops, ns, "scatter", "; ".join(notes), step_h, extra
        )
    return pd.DataFrame(rows)


def _not_a_curve(
    c: Criterion, labels: list[str], by: str, cell: str, step_h: float | None
) -> list[dict]:
    """Scatter rows of a criterion with a scalar limit: NaN, with the reason as the note."""
    n = len(labels) + (0 if by == "all" else 1)
    names = ", ".join(str(lim) for lim in _scalars(c))
    note = (
        f"scatter method not applicable: {names} is not a limit in the Hs x period plane; "
        "use the series rows"
    )
    return _rows(
        criterion_name(c),
        labels if by == "all" else labels + ["all"],
        [0.0] * n,
        [0] * n,
        "scatter",
        note,
        step_h,
        {"binning_bound": [float("nan")] * n, "cell": [cell] * n},
    )


def operability(
    frame: pd.DataFrame,
    limits: Sequence[Criterion],
    *,
    by: str = "month",
    method: str = "both",
    hs_step: float = 0.5,
    t_step: float = 1.0,
    cell: str = "centre",
    heading_deg: float | None = None,
    gamma: GammaArg = None,
) -> pd.DataFrame:
    """Operability table by ``method`` (``series``, ``scatter`` or ``both`` side by side).

    With ``both``, scatter rows also carry ``difference`` = scatter - series.
    Columns: ``limit, period, method, operability, downtime, n_steps, hours,
    note[, binning_bound, cell, difference]``; fractions between 0 and 1.
    """
    check_choice("method", method, OPERABILITY_METHODS)
    parts = []
    if method in ("series", "both"):
        parts.append(operability_series(frame, limits, by=by, heading_deg=heading_deg, gamma=gamma))
    if method in ("scatter", "both"):
        sc = operability_scatter(
            frame,
            limits,
            by=by,
            hs_step=hs_step,
            t_step=t_step,
            cell=cell,
            heading_deg=heading_deg,
            gamma=gamma,
        )
        if method == "both":
            sc["difference"] = sc["operability"].to_numpy() - parts[0]["operability"].to_numpy()
        parts.append(sc)
    out = pd.concat(parts, ignore_index=True)
    order = {lab: k for k, lab in enumerate(dict.fromkeys(out["limit"]))}
    out["_o"] = out["limit"].map(order)
    out["_m"] = out["method"].map({"series": 0, "scatter": 1})
    return (
        out.sort_values(["_o", "_m"], kind="stable")
        .drop(columns=["_o", "_m"])
        .reset_index(drop=True)
    )


def table_8_2(result: pd.DataFrame, *, method: str = "series", period: str = "all") -> pd.DataFrame:
    """The RP-H103 Table 8-2 form: ``criterion, downtime_pct, operability_pct`` for one period."""
    sel = result[(result["method"] == method) & (result["period"] == period)]
    if sel.empty:
        raise DataError(f"no {method} rows for period {period!r} in the operability result")
    return pd.DataFrame(
        {
            "criterion": sel["limit"].to_numpy(),
            "downtime_pct": 100.0 * sel["downtime"].to_numpy(),
            "operability_pct": 100.0 * sel["operability"].to_numpy(),
        }
    )
