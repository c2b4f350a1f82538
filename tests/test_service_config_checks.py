"""Service config checks of issue 23: report file names that collide, cron expressions that never
fire or mean something else than in cron, output folders that cannot be resolved."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta, timezone

import pytest

from wxops.service.config import cron_trigger, load_service_config
from wxops.weather.errors import ConfigError

OP = 'name = "{name}"\nt_pop_h = 12\n[limits.hs]\nop_lim = 2.0\nalpha = 0.8\n'


def _config(tmp_path, jobs: str):
    cfg = tmp_path / "service.toml"
    cfg.write_text(jobs)
    return cfg


def _job(name, ops, out="out", sched="interval_s = 60"):
    return (
        f'[[job]]\nname = "{name}"\n{sched}\nsite = "field"\noperations = {ops!r}\n'
        f'output_dir = "{out}"\n'.replace("'", '"')
    )


def _problems(cfg) -> list[str]:
    with pytest.raises(ConfigError) as e:
        load_service_config(cfg)
    return [ln.strip() for ln in str(e.value).splitlines()[1:]]


def test_operation_names_that_map_to_one_file_are_a_collision(tmp_path):
    for f, n in [("a", "spool lift"), ("b", "spool_lift"), ("c", "Spool Lift"), ("d", "tow")]:
        (tmp_path / f"{f}.toml").write_text(OP.format(name=n))
    cfg = _config(tmp_path, _job("nightly", ["a.toml", "b.toml", "d.toml", "c.toml"]))
    probs = _problems(cfg)
    out = tmp_path / "out"
    assert probs == [
        "job[0] ('nightly').operations[1] (b.toml).name: operation names 'spool lift' "
        "(job[0] ('nightly').operations[0] (a.toml)) and 'spool_lift' both name the report file "
        f"spool_lift.json/.html in {out}: rename one",
        # a case-insensitive file system makes Spool_Lift.json and spool_lift.json one file
        "job[0] ('nightly').operations[3] (c.toml).name: operation names 'spool lift' "
        "(job[0] ('nightly').operations[0] (a.toml)) and 'Spool Lift' both name the report file "
        f"Spool_Lift.json/.html in {out}: rename one",
    ]
    # the same file listed twice is the same collision; distinct names are fine
    cfg.write_text(_job("nightly", ["a.toml", "a.toml"]))
    assert (
        "operation name 'spool lift', also of job[0] ('nightly').operations[0]" in _problems(cfg)[0]
    )
    cfg.write_text(_job("nightly", ["a.toml", "d.toml"]))
    assert [j.name for j in load_service_config(cfg).jobs] == ["nightly"]


def test_two_jobs_writing_one_folder_are_a_collision(tmp_path):
    (tmp_path / "a.toml").write_text(OP.format(name="lift"))
    (tmp_path / "b.toml").write_text(OP.format(name="tow"))
    cfg = _config(tmp_path, _job("one", ["a.toml"]) + _job("two", ["b.toml"], out="./out/"))
    assert _problems(cfg) == [
        f"job[1] ('two').output_dir: {tmp_path / 'out'} is also the output folder of job[0] "
        "('one'): both jobs would write index.html there; give each job its own output_dir"
    ]
    cfg.write_text(_job("one", ["a.toml"]) + _job("two", ["b.toml"], out="out/two"))
    assert len(load_service_config(cfg).jobs) == 2


@pytest.mark.parametrize(
    ("cron", "why"),
    [
        (
            "0 0 30 2 *",
            "never fires in the next 8 years: no date has day-of-month '30' in month '2'",
        ),
        ("0 0 31 4,6,9,11 *", "never fires in the next 8 years: no date has day-of-month '31'"),
        ("0 0 1 * 1", "restricts both day-of-month ('1') and day-of-week ('1')"),
        ("0 0 * * 8", "'8' is not a day (0-7, 0 and 7 are Sunday, or sun..sat)"),
        ("0 0 * * 5-1", "range '5-1' runs backwards"),
    ],
)
def test_cron_that_never_fires_or_is_ambiguous_is_refused(tmp_path, cron, why):
    (tmp_path / "a.toml").write_text(OP.format(name="lift"))
    cfg = _config(tmp_path, _job("nightly", ["a.toml"], sched=f'cron = "{cron}"'))
    (line,) = _problems(cfg)
    assert line.startswith("job[0] ('nightly').cron: ") and why in line, line


@pytest.mark.parametrize(
    ("dow", "days"),
    [
        ("*", set(range(7))),
        ("1", {1}),
        ("0", {0}),
        ("7", {0}),
        ("1-5", {1, 2, 3, 4, 5}),
        ("*/2", {0, 2, 4, 6}),
        ("5-7", {5, 6, 0}),
        ("sat,sun", {6, 0}),
        ("mon-wed,fri", {1, 2, 3, 5}),
        ("1-6/2", {1, 3, 5}),
    ],
)
def test_cron_day_of_week_means_what_it_means_in_cron(dow, days):
    """Oracle: cron(5) numbers days 0 (or 7) = Sunday .. 6 = Saturday; the fire days over three
    weeks are compared with a plain day-by-day loop over that rule (APScheduler's own
    ``from_crontab`` reads 1 as Tuesday)."""
    start = datetime(2026, 12, 20, tzinfo=UTC)  # a Sunday
    trig = cron_trigger(f"0 18 * * {dow}")
    fired, t = [], start
    while True:
        t = trig.get_next_fire_time(None, t)
        if t >= start + timedelta(days=21):
            break
        fired.append(t.date())
        t += timedelta(seconds=1)
    expected = [
        (start + timedelta(days=k)).date()
        for k in range(21)
        if (start + timedelta(days=k)).isoweekday() % 7 in days  # isoweekday: Sunday = 7
    ]
    assert fired == expected


def test_output_dir_that_is_a_symlink_loop_names_the_folder(tmp_path):
    (tmp_path / "a.toml").write_text(OP.format(name="lift"))
    (tmp_path / "loop").symlink_to("loop")
    cfg = _config(tmp_path, _job("nightly", ["a.toml"], out="loop/out"))
    assert _problems(cfg) == [
        f"job[0] ('nightly').output_dir: {tmp_path / 'loop' / 'out'}: cannot be resolved: a "
        "symlink loop (a link that points back to itself)"
    ]
