"""Helpers of the service tests (test_service*.py): a job folder with an operation and a service
config, forecasts cut from NORA10 and re-stamped, and the real service started as a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd

from wxops.weather.hindcast_forecast import hindcast_as_forecast

REPO = Path(__file__).resolve().parents[1]

#: the forecast issue of the hardening tests, and their "now" two hours on
ISSUED = pd.Timestamp("2030-01-10T12:00Z")
NOW = ISSUED + pd.Timedelta(hours=2)


#: a driver run instead of ``python -m wxops.cli`` (``serve(driver=...)``): it hangs where the test
#: kills it (kill -9 or SIGTERM mid-job)
KILL_DRIVER = r'''
"""Run the wxops CLI with the store's connections wrapped: after the first statement matching
$WXOPS_KILL_AT, touch $WXOPS_KILL_MARKER and hang ($WXOPS_HANG_S, default 120 s), so the test can
kill -9 (or SIGTERM) the process there."""
import os, re, sys, time
from pathlib import Path
from wxops.weather import store as st

pattern, marker = re.compile(os.environ["WXOPS_KILL_AT"]), Path(os.environ["WXOPS_KILL_MARKER"])
hang_s = float(os.environ.get("WXOPS_HANG_S", "120"))


class Con:
    def __init__(self, con):
        self._con = con

    def __getattr__(self, k):
        return getattr(self._con, k)

    def execute(self, sql, *a, **k):
        r = self._con.execute(sql, *a, **k)
        if pattern.search(sql) and not marker.exists():
            marker.write_text("here")
            time.sleep(hang_s)
        return r


_connect = st.Store._connect


def connect(self, *a, **k):  # every connection (a job reconnects between its write sessions)
    return Con(_connect(self, *a, **k))


st.Store._connect = connect
from wxops.cli import main
sys.argv = ["wxops", *sys.argv[1:]]
main()
'''


def serve(
    cfg: Path,
    db: Path,
    driver: Path | None = None,
    extra_env: dict | None = None,
    log: Path | None = None,
    output: int = subprocess.PIPE,
) -> subprocess.Popen:
    """``wxops --db DB serve --config CFG`` in a child process (the real service, its own pid).

    ``driver``: a script run instead of ``-m wxops.cli`` (the kill driver); ``output``: where its
    stdout and stderr go (``subprocess.DEVNULL`` for a long run nobody reads).
    """
    head = [sys.executable, str(driver)] if driver else [sys.executable, "-m", "wxops.cli"]
    cmd = [*head, "--db", str(db), "serve", "--config", str(cfg)] + (
        ["--log-file", str(log)] if log else []
    )
    return subprocess.Popen(
        cmd,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO), **(extra_env or {})},
        stdout=output,
        stderr=output,
        text=True,
    )


def nora10(real_data: Path) -> pd.DataFrame:
    """The NORA10 test record of the real data folder: hs [m], tp [s], wind_speed [m/s]."""
    raw = pd.read_csv(
        real_data / "nora10" / "NORA_test.txt",
        sep=r"\s+",
        skiprows=4,
        header=None,
        usecols=[0, 1, 2, 3, 8, 16, 17],
        names=["y", "m", "d", "h", "wind_speed", "hs", "tp"],
    )
    t = pd.to_datetime(dict(year=raw.y, month=raw.m, day=raw.d, hour=raw.h), utc=True)
    return raw[["hs", "tp", "wind_speed"]].set_index(pd.DatetimeIndex(t, name="time"))


def forecast_file(h: pd.DataFrame, hind_issue: str, issued: pd.Timestamp, path: Path) -> Path:
    """A NORA10 slice issued at ``hind_issue``, re-stamped so that it is issued at ``issued``."""
    fc = hindcast_as_forecast(h, [hind_issue], horizon_h=84)
    shift = issued - pd.Timestamp(hind_issue)
    fc["time"] = fc["time"] + shift
    fc["issued"] = fc["issued"] + shift
    fc.to_csv(path, index=False)
    return path


def service_setup(
    tmp: Path,
    real_data: Path,
    *,
    planned: pd.Timestamp,
    interval: float | None = None,
    extra_job: str = "",
    settle_s: float = 0,
) -> Path:
    """A job folder in ``tmp``: ``incoming/``, the operation ``ops/lift.toml`` planned at
    ``planned``, and ``service.toml`` with the job ``nightly`` (every ``interval`` s [s], else a
    daily cron) plus ``extra_job``. Returns the config file."""
    (tmp / "incoming").mkdir()
    (tmp / "ops").mkdir()
    (tmp / "ops" / "lift.toml").write_text(
        f'name = "spool lift"\nt_pop_h = 12\nt_c_h = 6\nplanned_start = "{planned.isoformat()}"\n'
        '[limits.hs]\nop_lim = 2.5\nalpha = "os-h101-4-1"\n[limits.wind_speed]\nop_lim = 15\nalpha = 0.85\n'
    )
    sched = f"interval_s = {interval}\nrun_at_start = true" if interval else 'cron = "0 18 * * *"'
    cfg = tmp / "service.toml"
    cfg.write_text(
        f'settle_s = {settle_s}\n[[job]]\nname = "nightly"\n{sched}\nsite = "field"\n'
        'ingest = { glob = "incoming/*.csv", kind = "forecast", dataset = "met" }\n'
        'operations = ["ops/lift.toml"]\noutput_dir = "out"\n' + extra_job
    )
    return cfg


def with_a_failing_job(tmp_path: Path, real_data: Path) -> tuple[pd.DataFrame, pd.Timestamp, Path]:
    """The set-up of :func:`service_setup` with its job every second, on a forecast issued an hour
    ago, beside a job ``broken`` that fails every second (its output folder is a file).

    Returns the NORA10 series, the issue time and the config file.
    """
    h = nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    (tmp_path / "blocker").write_text("a file where the failing job's output folder should be")
    broken = (
        '[[job]]\nname = "broken"\ninterval_s = 1\nrun_at_start = true\nsite = "field"\n'
        'operations = ["ops/lift.toml"]\noutput_dir = "blocker"\n'
    )
    cfg = service_setup(
        tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=1, extra_job=broken
    )
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    return h, issued, cfg


#: a reader process for the soak tests: for $WXOPS_READ_S seconds, open the store read-only and read
#: the service's history (as `wxops history` does), every $WXOPS_READ_EVERY_S; prints one JSON line
#: {"calls", "failures", "max_s", "errors"} (the first three error messages)
READER = r"""
import json, os, sys, time
from wxops.service.store import history
from wxops.weather.store import Store

db, until = sys.argv[1], time.monotonic() + float(os.environ.get("WXOPS_READ_S", "10"))
every = float(os.environ.get("WXOPS_READ_EVERY_S", "0.2"))
calls = failures = 0
worst, errors = 0.0, []
while time.monotonic() < until:
    t0 = time.monotonic()
    try:
        with Store(db, read_only=True) as s:
            history(s, runs=True, limit=5)
            history(s, limit=5)
    except Exception as exc:
        failures += 1
        errors.append(f"{type(exc).__name__}: {exc}"[:300])
    calls += 1
    worst = max(worst, time.monotonic() - t0)
    time.sleep(every)
print(json.dumps({"calls": calls, "failures": failures, "max_s": round(worst, 3), "errors": errors[:3]}))
"""


def readers(db: Path, n: int, seconds: float, script: Path, every_s: float = 0.2) -> list:
    """``n`` reader processes (:data:`READER`) started now, each reading for ``seconds``."""
    script.write_text(READER)
    env = {
        **os.environ,
        "PYTHONPATH": str(REPO),
        "WXOPS_READ_S": str(seconds),
        "WXOPS_READ_EVERY_S": str(every_s),
    }
    return [
        subprocess.Popen(
            [sys.executable, str(script), str(db)],
            cwd=REPO,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(n)
    ]
