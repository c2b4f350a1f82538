"""Service commands: ``serve``, ``run-job``, ``history``."""

from __future__ import annotations

from pathlib import Path

import click

from wxops.context import AppContext, pass_app
from wxops.output import emit, format_option
from wxops.params import HISTORY_MAX_ROWS, Int, Time

__all__ = ["COMMANDS"]


def _explicit_store(command: str, app: AppContext, config_db: Path | None) -> Path:
    """The store a service command uses: the config's ``db``, else --db, else $WXOPS_DB; never a default.

    The service and run-job write to the store unattended, so they refuse to create
    ``./wxops.duckdb`` in whatever folder they happen to be started from.
    """
    import os

    if config_db is not None:
        return config_db
    root = click.get_current_context().find_root()
    if root.params.get("db") is not None or os.environ.get("WXOPS_DB"):
        return app.db_path
    from wxops.weather.errors import InputError

    raise InputError(
        f"{command} needs an explicit store: give --db FILE, set $WXOPS_DB, or name db in the "
        f"service config (it does not fall back to ./{app.db_path.name})"
    )


_config_option = click.option(
    "--config",
    "config_path",
    required=True,
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Service config (TOML with [[job]] tables).",
)


@click.command()
@_config_option
@click.option(
    "--log-file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Also write the log to this file.",
)
@pass_app
def serve(app: AppContext, config_path: Path, log_file: Path | None) -> None:
    """Run the go/no-go jobs of a service config on their schedules until SIGTERM/SIGINT/SIGQUIT.

    The whole config (and every operation file) is validated first: any
    problem stops it with exit 1 before the service starts. Misfire policy: a
    run missed by at most misfire_grace_s (machine asleep, or a cron job's run
    while the service was down) runs once, as soon as possible; older misses
    are skipped and logged. One run of a job at a time; a failing run is
    recorded as failed and the service carries on. Signals: SIGTERM, SIGINT
    and SIGQUIT stop it within 10 s, mid-job included (the running job ends
    at its next step and is not recorded; one stuck longer is left and its
    open transaction discarded; exit 0; repeated signals are ignored); SIGHUP
    reloads the config (kept as it was when the new one is invalid); SIGUSR1
    logs the status (each job's next run, the running job); SIGKILL cannot
    be caught (the store stays consistent); others are the default. Readers
    (history, any read-only command) are never locked out for long: a job
    holds the store only while it writes. Files are
    ingested once unchanged for settle_s (default 5 s); reports stay inside
    output_dir. The store must be explicit (--db, $WXOPS_DB or db in the
    config). Logs go to stderr (and --log-file).

    \b
    Example:
      wxops --db field.duckdb serve --config data/examples/service.toml --log-file wxops.log
    """
    import logging
    import os

    from wxops.service.config import load_service_config
    from wxops.service.scheduler import serve as run_service
    from wxops.service.scheduler import setup_logging

    config = load_service_config(config_path)
    db = _explicit_store("serve", app, config.db)
    setup_logging(log_file)
    code = run_service(config, db=db)
    # Every store is closed and every job has ended or been left: exit now, bounded, instead of
    # the interpreter's teardown (seconds on a loaded machine; the stop must take < 10 s).
    logging.shutdown()
    os._exit(code)


@click.command("run-job")
@click.argument("name")
@_config_option
@click.option(
    "--now", default=None, type=Time(), help="Decision time (ISO, UTC) [default: the clock]."
)
@format_option
@pass_app
def run_job_cmd(app: AppContext, name: str, config_path: Path, now: str | None, fmt: str) -> None:
    """Run one job of a service config now (for system cron or a CI pipeline); exit 1 if it fails.

    \b
    Example:
      wxops --db field.duckdb run-job nightly --config data/examples/service.toml
    """
    from wxops.service.config import load_service_config
    from wxops.service.job import run_job
    from wxops.service.scheduler import setup_logging

    config = load_service_config(config_path)
    db = _explicit_store("run-job", app, config.db)
    config.job(name)  # an unknown job is an error before anything is logged or opened
    setup_logging()
    res = run_job(config, name, db=db, trigger="manual", now=now)
    emit(
        [
            {
                "operation": d["operation"],
                "decision": d["decision"],
                "planned_start": d["planned_start"],
                "earliest_go": d["earliest_go"],
                "reason": d["reason"],
            }
            for d in res.decisions
        ]
        or [{"job": res.job, "status": res.status, "error": res.error}],
        fmt,
    )
    if res.status != "ok":
        raise SystemExit(1)


@click.command()
@click.option("--job", default=None, help="Only this job.")
@click.option("--operation", default=None, help="Only this operation (by name).")
@click.option("--runs", is_flag=True, help="List runs instead of decisions.")
@click.option(
    "--limit",
    type=Int(1, HISTORY_MAX_ROWS),
    default=50,
    show_default=True,
    help=f"Newest N rows (1 .. {HISTORY_MAX_ROWS}).",
)
@format_option
@pass_app
def history(
    app: AppContext, job: str | None, operation: str | None, runs: bool, limit: int, fmt: str
) -> None:
    """Past go/no-go decisions (or runs) the service and run-job recorded.

    \b
    Examples:
      wxops history --job nightly
      wxops history --operation "spool lift" --format json
      wxops history --runs
    """
    from wxops.service.store import history as get_history

    emit(
        get_history(
            app.store(read_only=True), job=job, operation=operation, runs=runs, limit=limit
        ),
        fmt,
    )


COMMANDS: list[click.Command] = [serve, run_job_cmd, history]
