"""Make tests/data/store_before_namespaces.duckdb with wxops as of commit bd196e5 (data migrations 1-5).

Run with THAT version installed (it writes the service tables through data migration 2):
``python tests/data/make_store_before_namespaces.py /tmp/x/store_before_namespaces.duckdb``
then ``gzip -9`` the file into tests/data/. Kept as the record of how the fixture was made.
"""

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.service.store import record_run, remember_file
from wxops.weather.ingest import ingest_files
from wxops.weather.store import Store

out = Path(sys.argv[1])
d = out.parent
t = pd.date_range("2000-01-01", periods=48, freq="h")
csv = d / "old.csv"
pd.DataFrame({"time": t.strftime("%Y-%m-%dT%H:%M"), "hs": np.linspace(0.5, 3, t.size)}).to_csv(
    csv, index=False
)
with Store(out) as s:
    ingest_files(s, [csv], site="old", progress=False)
    remember_file(
        s,
        Path("/in/old.csv"),
        "ab" * 32,
        job="nightly",
        site="old",
        kind="hindcast",
        status="ingested",
    )
    record_run(
        s,
        job="nightly",
        site="old",
        trigger="manual",
        started_at=pd.Timestamp("2026-12-01T00:00Z"),
        status="ok",
        decisions=[
            (
                "lift",
                "lift.toml",
                {
                    "decision": "GO",
                    "now": "2026-12-01T00:00:00Z",
                    "reason": "window found",
                    "t_r_h": 6.0,
                },
            )
        ],
    )
    print(s.con.execute("SELECT * FROM schema_migrations").fetchall())
