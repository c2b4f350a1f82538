"""Alpha factors for weather-restricted operations (RP-H103 8.4.2, DNV-OS-H101 2011 Sec. 4 B700).

The forecast must stay below ``OP_WF = alpha * OP_LIM`` (``alpha <= 1``).
Alpha tables are **data** (``weather/alpha_tables/*.csv``, one file per table
with its source and confidence in ``# key: value`` header lines); a user's own
table in the same format is loaded from a file. Lookup rule (ALPHA.md):

* row: the first tabulated ``T_POP`` (or lead time) ``>= x``; rows are steps,
  never interpolated; beyond the last row there is no alpha (refused);
* column: linear interpolation in ``OP_LIM`` between the tabulated values;
  above the last column the last value; below the first column "case by case":
  refused unless the caller supplies a value (``below_min``);
* a ``category`` table (the wind Table 4-6) picks its column by name.

A table indexed by ``lead_h`` (later editions, DNVGL-ST-N001) gives alpha per
forecast lead time, capped at ``T_POP`` (:meth:`AlphaTable.alpha_at_lead`).

The weather-restricted threshold is a property of the selected standard
(:data:`STANDARDS`): RP-H103 8.4.1.1 ``T_R < 72 h``; OS-H101 2011 B501
``T_R < 96 h`` and ``T_POP < 72 h``; ST-N001 ``T_POP < 72 h``.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.weather.errors import ConfigError, InputError

__all__ = [
    "AlphaTable",
    "AlphaSpec",
    "Standard",
    "STANDARDS",
    "DEFAULT_TABLE",
    "DEFAULT_STANDARD",
    "TABLE_DIR",
    "shipped_tables",
    "load_alpha_table",
    "parse_alpha_table",
    "get_standard",
    "alpha_lookup",
]

TABLE_DIR = Path(__file__).resolve().parent / "alpha_tables"
DEFAULT_TABLE = "os-h101-4-1"
DEFAULT_STANDARD = "os-h101-2011"


@dataclass(frozen=True)
class Standard:
    """Weather-restricted threshold of a standard (RP-H103 8.4.1.1, 8.5.1.1; ALPHA.md).

    An operation is weather-restricted when ``T_R < t_r_below_h`` (if set) and
    ``T_POP < t_pop_below_h`` (if set) [h]; otherwise it is unrestricted and
    designed on extreme-value statistics: no alpha applies.
    """

    name: str
    title: str
    t_r_below_h: float | None
    t_pop_below_h: float | None

    def is_weather_restricted(self, t_pop_h: float, t_r_h: float) -> bool:
        ok = True
        if self.t_r_below_h is not None:
            ok &= t_r_h < self.t_r_below_h
        if self.t_pop_below_h is not None:
            ok &= t_pop_h < self.t_pop_below_h
        return bool(ok)

    def describe(self) -> str:
        parts = []
        if self.t_r_below_h is not None:
            parts.append(f"T_R < {self.t_r_below_h:g} h")
        if self.t_pop_below_h is not None:
            parts.append(f"T_POP < {self.t_pop_below_h:g} h")
        return f"{self.title}: weather-restricted when " + " and ".join(parts)


STANDARDS: dict[str, Standard] = {
    "rp-h103-2010": Standard("rp-h103-2010", "DNV-RP-H103 (2010) 8.4.1.1", 72.0, None),
    "os-h101-2011": Standard("os-h101-2011", "DNV-OS-H101 (2011) Sec. 4 B501", 96.0, 72.0),
    "st-n001": Standard("st-n001", "DNVGL-ST-N001", None, 72.0),
}
_STANDARD_ALIASES = {
    "rp-h103": "rp-h103-2010",
    "os-h101": "os-h101-2011",
    "dnvgl-st-n001": "st-n001",
    "dnv-rp-h103": "rp-h103-2010",
    "dnv-os-h101": "os-h101-2011",
}


def get_standard(name: str | None) -> Standard:
    """The :class:`Standard` named ``name`` (default ``os-h101-2011``, the default table's)."""
    key = (name or DEFAULT_STANDARD).strip().lower()
    key = _STANDARD_ALIASES.get(key, key)
    if key not in STANDARDS:
        raise ConfigError(f"unknown standard {name!r}; choose one of {', '.join(STANDARDS)}")
    return STANDARDS[key]


@dataclass(frozen=True)
class AlphaTable:
    """One alpha table: ``values[i, j]`` for row bound ``rows_h[i]`` and column ``columns[j]``.

    Attributes
    ----------
    index : ``"t_pop_h"`` (rows are T_POP upper bounds [h]) or ``"lead_h"``
        (rows are forecast lead-time upper bounds [h]).
    columns_kind : ``"op_lim"`` (numeric OP_LIM columns, interpolated) or
        ``"category"`` (named columns, chosen by name).
    parameter : the limited variable the table is for (``hs``, ``wind_speed``).
    """

    name: str
    rows_h: np.ndarray
    columns: tuple
    values: np.ndarray
    index: str = "t_pop_h"
    columns_kind: str = "op_lim"
    parameter: str = "hs"
    meta: dict = field(default_factory=dict)
    path: str | None = None

    # ---- rows -----------------------------------------------------------
    def row_index(self, x_h: float | np.ndarray) -> np.ndarray:
        """Index of the first tabulated row bound ``>= x_h`` (steps); InputError beyond the last."""
        x = np.atleast_1d(np.asarray(x_h, dtype=float))
        what = "T_POP" if self.index == "t_pop_h" else "lead time"
        if np.any(~np.isfinite(x)) or np.any(x < 0):
            raise InputError(
                f"alpha table {self.name}: {what} must be a finite number >= 0 h, got {x_h}"
            )
        last = self.rows_h[-1]
        if np.any(x > last):
            raise InputError(
                f"alpha table {self.name}: {what} {float(np.max(x)):g} h is beyond the table's "
                f"last row ({what} <= {last:g} h): no alpha (weather-unrestricted operation, or "
                "use a table that covers it)"
            )
        return np.searchsorted(self.rows_h, x, side="left")

    # ---- columns --------------------------------------------------------
    def _row_alpha(
        self,
        row: np.ndarray,
        op_lim: float | np.ndarray | None,
        column: str | None,
        below_min: float | None,
    ) -> np.ndarray:
        vals = self.values[row]  # (n, ncol)
        if self.columns_kind == "category":
            if column is None:
                raise InputError(
                    f"alpha table {self.name} has named columns "
                    f"({', '.join(self.columns)}): give alpha_column"
                )
            if column not in self.columns:
                raise InputError(
                    f"alpha table {self.name}: unknown column {column!r}; "
                    f"choose one of {', '.join(self.columns)}"
                )
            return vals[:, self.columns.index(column)]
        if op_lim is None:
            raise InputError(f"alpha table {self.name}: OP_LIM is needed for the lookup")
        x = np.broadcast_to(np.asarray(op_lim, dtype=float), (vals.shape[0],)).copy()
        cols = np.asarray(self.columns, dtype=float)
        low = x < cols[0]
        if np.any(low & ~np.isnan(x)) and below_min is None:
            raise InputError(
                f"alpha table {self.name}: OP_LIM {float(np.nanmin(x)):g} is below the first "
                f"column ({cols[0]:g}); the standard says case by case: give the alpha value "
                "yourself (a number, or alpha_below_min)"
            )
        # linear interpolation in OP_LIM per row; the end values hold beyond the last column
        r = np.arange(vals.shape[0])
        if cols.size == 1:
            out = vals[:, 0].copy()
        else:
            xc = np.clip(np.nan_to_num(x, nan=cols[0]), cols[0], cols[-1])
            j = np.clip(np.searchsorted(cols, xc, side="right") - 1, 0, cols.size - 2)
            frac = (xc - cols[j]) / (cols[j + 1] - cols[j])
            out = vals[r, j] + frac * (vals[r, j + 1] - vals[r, j])
        if below_min is not None:
            out = np.where(low, float(below_min), out)
        return np.where(np.isnan(x), np.nan, out)

    def alpha(
        self,
        t_pop_h: float,
        op_lim: float | np.ndarray | None = None,
        *,
        column: str | None = None,
        below_min: float | None = None,
    ) -> float | np.ndarray:
        """Alpha for an operation of ``T_POP = t_pop_h`` [h] and ``OP_LIM = op_lim``.

        ``op_lim`` may be an array (e.g. a limiting Hs per forecast step); the
        result then has its shape. For a ``lead_h`` table this returns the
        alpha at lead time ``t_pop_h`` (use :meth:`alpha_at_lead`).
        """
        scalar = op_lim is None or np.ndim(op_lim) == 0
        op = np.atleast_1d(np.asarray(op_lim, dtype=float)) if op_lim is not None else None
        n = 1 if op is None else op.size
        row = np.repeat(self.row_index(t_pop_h), n)
        out = self._row_alpha(row, op, column, below_min)
        return float(out[0]) if scalar else out

    def alpha_at_lead(
        self,
        lead_h: np.ndarray,
        op_lim: float | np.ndarray | None,
        *,
        t_pop_h: float,
        column: str | None = None,
        below_min: float | None = None,
    ) -> np.ndarray:
        """Alpha per forecast step by lead time (ST-N001 style), the lead capped at ``T_POP`` [h].

        For a ``t_pop_h`` table the alpha of row ``T_POP`` is returned for every step.
        """
        lead = np.asarray(lead_h, dtype=float)
        if self.index == "t_pop_h":
            row = np.repeat(self.row_index(t_pop_h), lead.size)
        else:
            row = self.row_index(np.minimum(np.maximum(lead, 0.0), t_pop_h))
        op = None if op_lim is None else np.broadcast_to(np.asarray(op_lim, float), lead.shape)
        return self._row_alpha(row, op, column, below_min)

    def to_frame(self) -> pd.DataFrame:
        """The table as a DataFrame (index: row bound [h]; columns: OP_LIM or names)."""
        cols = [f"{c:g}" if self.columns_kind == "op_lim" else c for c in self.columns]
        return pd.DataFrame(self.values, index=pd.Index(self.rows_h, name=self.index), columns=cols)

    def to_csv(self) -> str:
        """The table in the shipped file format (header comments + CSV); each alpha in the shortest
        text that reads back to the same value (a fitted table is written exactly)."""
        meta = {
            "name": self.name,
            **{k: v for k, v in self.meta.items() if k != "name"},
            "parameter": self.parameter,
            "index": self.index,
            "columns": "op_lim_m" if self.columns_kind == "op_lim" else "category",
        }
        head = "".join(f"# {k}: {v}\n" for k, v in meta.items())
        body = self.to_frame().to_csv(lineterminator="\n")
        return head + body


@dataclass(frozen=True)
class AlphaSpec:
    """Where alpha comes from: a fixed number, or a table (row by T_POP or lead time)."""

    value: float | None = None
    table: AlphaTable | None = None
    column: str | None = None
    below_min: float | None = None

    @property
    def label(self) -> str:
        return f"{self.value:g}" if self.table is None else self.table.name

    def resolve(
        self, t_pop_h: float, op_lim: float | np.ndarray, lead_h: np.ndarray | None = None
    ) -> float | np.ndarray:
        """Alpha for ``T_POP`` and ``OP_LIM`` (per step by lead time for a ``lead_h`` table)."""
        if self.table is None:
            return float(self.value)  # type: ignore[arg-type]
        op = None if self.table.columns_kind == "category" else op_lim
        if self.table.index == "lead_h":
            lead = np.zeros(1) if lead_h is None else lead_h
            return self.table.alpha_at_lead(
                lead, op, t_pop_h=t_pop_h, column=self.column, below_min=self.below_min
            )
        if np.ndim(op_lim) == 0 or op is None:
            return self.table.alpha(t_pop_h, op, column=self.column, below_min=self.below_min)
        return self.table.alpha(
            t_pop_h, np.asarray(op_lim, float), column=self.column, below_min=self.below_min
        )


def shipped_tables() -> pd.DataFrame:
    """The alpha tables shipped with wxops: name, title, standard, confidence, arrangement."""
    rows = []
    for p in sorted(TABLE_DIR.glob("*.csv")):
        t = load_alpha_table(p)
        rows.append(
            {
                "name": t.name,
                "title": t.meta.get("title", ""),
                "parameter": t.parameter,
                "index": t.index,
                "rows_h": ",".join(f"{r:g}" for r in t.rows_h),
                "standard": t.meta.get("standard", ""),
                "confidence": t.meta.get("confidence", ""),
                "arrangement": t.meta.get("arrangement", ""),
            }
        )
    return pd.DataFrame(rows)


def parse_alpha_table(text: str, *, source: str = "<text>", name: str | None = None) -> AlphaTable:
    """Parse the alpha-table file format (``# key: value`` header lines, then CSV).

    The first CSV column is the row bound (``t_pop_h`` or ``lead_h``) [h]; the
    other column headers are OP_LIM values (``# columns: op_lim_m``, the
    default) or names (``# columns: category``). Every problem is reported at once.
    """
    meta: dict[str, str] = {}
    lines = text.splitlines()
    body_start = 0
    for i, line in enumerate(lines):
        s = line.strip()
        if s.startswith("#"):
            if ":" in s:
                k, v = s[1:].split(":", 1)
                meta[k.strip().lower()] = v.strip()
            body_start = i + 1
        elif not s:
            body_start = i + 1
        else:
            break
    problems: list[str] = []
    try:
        df = pd.read_csv(io.StringIO("\n".join(lines[body_start:])), dtype=str)
    except Exception as exc:  # pandas raises several types
        raise ConfigError(f"{source}: cannot read the alpha table: {exc}") from exc
    if df.shape[1] < 2 or df.empty:
        raise ConfigError(
            f"{source}: an alpha table needs a row column and at least one "
            "alpha column, and at least one row"
        )
    index = str(df.columns[0]).strip().lower()
    if index not in ("t_pop_h", "lead_h"):
        problems.append(f"first column is {df.columns[0]!r}: it must be 't_pop_h' or 'lead_h'")
    kind = meta.get("columns", "op_lim_m").split()[0].lower()
    columns_kind = "category" if kind == "category" else "op_lim"
    headers = [str(c).strip() for c in df.columns[1:]]
    cols: tuple
    if columns_kind == "op_lim":
        try:
            cvals = [float(h) for h in headers]
            if any(c <= 0 for c in cvals) or np.any(np.diff(cvals) <= 0):
                problems.append(f"OP_LIM column headers {headers} must be positive and increasing")
            cols = tuple(cvals)
        except ValueError:
            problems.append(
                f"OP_LIM column headers {headers} must be numbers "
                "(or declare '# columns: category')"
            )
            cols = tuple(headers)
    else:
        cols = tuple(headers)
    line0 = body_start + 2  # 1-based line of the first data row
    rows = pd.to_numeric(df.iloc[:, 0].str.strip(), errors="coerce").to_numpy(float)
    vals = (
        df.iloc[:, 1:]
        .apply(lambda c: pd.to_numeric(c.str.strip(), errors="coerce"))
        .to_numpy(float)
    )
    ok_alpha = np.isfinite(vals) & (vals > 0) & (vals <= 1)
    for i, (row_h, raw_row, ok) in enumerate(zip(rows, df.iloc[:, 0], ok_alpha)):
        where = f"line {line0 + i}"
        if not np.isfinite(row_h) or row_h <= 0:
            problems.append(f"{where}: {index} {raw_row!r} must be a positive number of hours")
        bad = [h for h, good in zip(headers, ok) if not good]
        if bad:
            problems.append(f"{where}: alpha in column(s) {', '.join(bad)} must be in (0, 1]")
    if np.all(np.isfinite(rows)) and np.any(np.diff(rows) <= 0):
        problems.append(f"{index} rows must increase strictly")
    if problems:
        raise ConfigError(f"{source}: invalid alpha table:\n  - " + "\n  - ".join(problems))
    tname = name or meta.get("name") or Path(source).stem
    return AlphaTable(
        name=tname,
        rows_h=rows,
        columns=cols,
        values=vals,
        index=index,
        columns_kind=columns_kind,
        parameter=meta.get("parameter", "hs"),
        meta=meta,
        path=source,
    )


def load_alpha_table(
    name_or_path: str | Path | None = None, *, base_dir: Path | None = None
) -> AlphaTable:
    """A shipped table by name (``os-h101-4-1`` .. ``os-h101-4-6``; default 4-1) or a user file.

    A relative file path is taken against ``base_dir`` (e.g. the operation
    file's folder) when given.
    """
    key = str(name_or_path or DEFAULT_TABLE)
    shipped = TABLE_DIR / f"{key.lower()}.csv"
    if not key.lower().endswith(".csv") and shipped.is_file():
        path = shipped
    else:
        path = Path(key)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        if not path.is_file():
            names = ", ".join(p.stem for p in sorted(TABLE_DIR.glob("*.csv")))
            raise ConfigError(
                f"alpha table {key!r}: neither a shipped table ({names}) "
                f"nor a file ({path} not found)"
            )
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read the alpha table: {exc}") from exc
    return parse_alpha_table(text, source=str(path))


def alpha_lookup(
    t_pop_h: float,
    op_lim: float,
    *,
    table: str | Path | AlphaTable | None = None,
    column: str | None = None,
    below_min: float | None = None,
) -> dict:
    """``{"alpha", "op_wf", "op_lim", "t_pop_h", "table"}`` for one lookup (the ``wxops alpha`` call)."""
    t = table if isinstance(table, AlphaTable) else load_alpha_table(table)
    if t.index == "lead_h":
        a = float(
            t.alpha_at_lead(
                np.array([t_pop_h]), op_lim, t_pop_h=t_pop_h, column=column, below_min=below_min
            )[0]
        )
    else:
        a = float(t.alpha(t_pop_h, op_lim, column=column, below_min=below_min))  # scalar op_lim
    # 12 significant digits: drops interpolation noise (0.7675000000000001), keeps every real digit
    a = float(f"{a:.12g}")
    return {
        "alpha": a,
        "op_wf": float(f"{a * float(op_lim):.12g}"),
        "op_lim": float(op_lim),
        "t_pop_h": float(t_pop_h),
        "table": t.name,
    }
