"""``wxops demo``: the main job on the bundled data, end to end, offline.

Creates a store in the output folder, ingests the bundled series, runs every
analysis the product has and writes each result there (CSV/JSON, plots and the
report). Each step is a function ``(ctx) -> list[str]`` returning the lines it
prints; the list :data:`STEPS` is the job.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from weather.ingest import ingest_files
from weather.info import site_info
from weather.store import Store
from wxops.bundled import BUNDLED
from wxops.output import to_jsonable

__all__ = ["DemoContext", "run_demo", "STEPS"]


@dataclass
class DemoContext:
    """What the demo steps share: the output folder, the store and the files written."""

    out: Path
    store: Store
    written: list[Path] = field(default_factory=list)

    def write_json(self, name: str, data: object) -> Path:
        path = self.out / name
        path.write_text(json.dumps(to_jsonable(data), indent=2) + "\n")
        self.written.append(path)
        return path

    def write_csv(self, name: str, frame) -> Path:
        path = self.out / name
        frame.to_csv(path, index=not frame.index.equals(__import__("pandas").RangeIndex(len(frame))))
        self.written.append(path)
        return path


def step_ingest(ctx: DemoContext) -> list[str]:
    lines = []
    for b in BUNDLED:
        reports = ingest_files(ctx.store, b.paths(), site=b.site, kind=b.kind, provider=b.provider,
                               mapping=b.mapping, lat=b.lat, lon=b.lon, progress=False)
        n = sum(r.n_inserted for r in reports)
        lines.append(f"ingested {b.site}: {len(b.files)} file(s), {n} time steps ({b.kind}, {b.provider})")
    return lines


def step_info(ctx: DemoContext) -> list[str]:
    lines = []
    for b in BUNDLED:
        info = site_info(ctx.store, b.site)
        ctx.write_json(f"info_{b.site}.json", info)
        vars_ = ", ".join(f"{v} {d['count']}" for v, d in info["variables"].items())
        lines.append(f"{b.site}: {info['start']} .. {info['end']}, step {info['step_h']:g} h, "
                     f"{info['n_steps']} steps; valid values: {vars_}")
    return lines


STEPS: list[tuple[str, Callable[[DemoContext], list[str]]]] = [
    ("ingest the bundled series", step_ingest),
    ("summarise the store", step_info),
]


def run_demo(out: Path, *, echo: Callable[[str], None] = print) -> DemoContext:
    """Run every demo step into ``out`` (created; an existing demo store there is replaced)."""
    out.mkdir(parents=True, exist_ok=True)
    db = out / "wxops.duckdb"
    for stale in (db, db.with_suffix(".duckdb.wal")):
        stale.unlink(missing_ok=True)
    with Store(db) as store:
        ctx = DemoContext(out=out, store=store)
        for title, step in STEPS:
            t0 = time.perf_counter()
            lines = step(ctx)
            echo(f"== {title} ({time.perf_counter() - t0:.1f} s)")
            for line in lines:
                echo(f"   {line}")
    echo(f"store: {db}")
    echo(f"results: {out} ({len(ctx.written)} files)")
    return ctx
