"""Bad-input cases of the surfaces of issue 23 run by ``tests/test_bad_inputs.py``: report configs,
service configs and full disks (the ingest cases are in ``tests/bad_inputs_corpus.py``).

A case is one ``wxops`` command line (``{tmp}`` is the case's folder, ``{db}`` the corpus store)
with the files it reads, the symlinks it meets and whether the disk is full; its error must match
``pattern`` (searched in the whole message: a config error is one ``error:`` line followed by its
indented problems).
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: an operation file of the service cases (its name filled in)
OPERATION = 'name = "{name}"\nt_pop_h = 12\n[limits.hs]\nop_lim = 2.0\nalpha = 0.8\n'
#: a two-activity network of the report's campaign cases ({duration} of the first)
NETWORK = (
    'name = "n"\n[[activity]]\nname = "lift"\nduration_h = {duration}\nlimits = {{ hs_max = 2.5 }}\n'
    '[[activity]]\nname = "set down"\nduration_h = 2\nafter = ["lift"]\n'
)
#: a fleet of one installation vessel and a feeder (its rates filled in) [EUR/day]
FLEET = (
    'name = "f"\ncurrency = "EUR"\n[port]\nname = "p"\ndistance_nm = 20\n'
    '[[vessel]]\nname = "jack-up"\nspeed_kn = 10\nrates = {{ working = {rate}, waiting = {rate} }}\n'
    "mobilisation = {rate}\n"
    '[[vessel]]\nname = "feeder"\nspeed_kn = 8\ncapacity = 2\n'
    "[items]\ncount = 2\nload = {{ duration_h = 2 }}\n"
    '[[items.activity]]\nname = "install"\nduration_h = 4\nlimits = {{ hs_max = 3.0 }}\n'
    'with = "feeder"\n'
)


@dataclass
class CommandCase:
    id: str
    argv: list[str]  # after ``wxops --db {db}``
    pattern: str
    files: dict[str, str] = field(default_factory=dict)  # relative path -> text
    links: dict[str, str] = field(default_factory=dict)  # relative path -> symlink target
    full_disk: bool = False  # every write of wxops.files fails with ENOSPC
    keep: dict[str, str] = field(default_factory=dict)  # files that must still hold this text
    slow: bool = False  # renders a whole report: the slow tier only


def _report(site: str, toml: str, **files: str) -> dict:
    return {
        "argv": [
            "report",
            site,
            "--config",
            "{tmp}/r.toml",
            "--out",
            "{tmp}/r.html",
        ],
        "files": {"r.toml": toml, **files},
    }


def report_cases() -> list[CommandCase]:
    net = {"n.toml": NETWORK.format(duration=6)}
    out = [
        CommandCase(
            "report-starts-word",
            **_report("buoy", '[campaign]\nnetworks = ["n.toml"]\nstarts = "weekly"\n', **net),
            pattern=r"campaign\.starts: 'weekly' is not one of daily, hourly, step nor a date",
        ),
        CommandCase(
            "report-starts-date",
            **_report(
                "buoy",
                '[campaign]\nnetworks = ["n.toml"]\nstarts = "1996-01-02,1996-13-01"\n',
                **net,
            ),
            pattern=r"campaign\.starts: item 2 \('1996-13-01'\) is not one of daily, hourly, step",
        ),
        CommandCase(
            "report-starts-hourly-3h",
            **_report("three", '[campaign]\nnetworks = ["n.toml"]\nstarts = "hourly"\n', **net),
            pattern=r"campaign\.starts: 'hourly' asks for a start every hour, but the record's step "
            r"is 3 h: give starts = \"step\"",
        ),
        CommandCase(
            "report-starts-outside",
            **_report("buoy", '[campaign]\nnetworks = ["n.toml"]\nstarts = "2030-01-01"\n', **net),
            pattern=r"campaign\.starts: .*2030-01-01",
        ),
    ]
    for sec, key in (("climate", "variables"), ("data", "variables")):
        out.append(
            CommandCase(
                f"report-{sec}-variables",
                **_report("buoy", f'[{sec}]\n{key} = ["hs", "bogus"]\n'),
                pattern=rf"{sec}\.{key}\[1\]: 'bogus' is not a known variable \(known: hs, tp,",
            )
        )
    out.append(
        CommandCase(
            "report-climate-exceedance",
            **_report("buoy", '[climate]\nexceedance_variable = "hss"\n'),
            pattern=r"climate\.exceedance_variable: 'hss' is not a known variable",
        )
    )
    for k, (toml, pat) in enumerate(
        [
            (
                "[scatter]\nhs_bin_m = 1e-300\n",
                r"scatter\.hs_bin_m: must be a number in \[0\.01, 20\] m",
            ),
            (
                "[scatter]\nt_bin_s = 1e300\n",
                r"scatter\.t_bin_s: must be a number in \[0\.1, 60\] s",
            ),
            (
                "[persistence]\ndurations_h = [6, 1e300]\n",
                r"persistence\.durations_h\[1\]: must be a "
                r"number in \(0, 87660\] h \(got 1e\+300\)",
            ),
            ("[persistence]\nthresholds_hs_m = [1e300]\n", r"thresholds_hs_m\[0\]: .*\(0, 30\] m"),
            ("[persistence]\nmax_gap_h = 1e300\n", r"persistence\.max_gap_h: .*\[0, 87660\] h"),
            (
                "[climate]\nreturn_periods_y = [1e300]\n",
                r"return_periods_y\[0\]: .*\(0, 10000\] years",
            ),
            (
                "[persistence]\ndurations_h = [" + ", ".join(["6"] * 101) + "]\n",
                r"persistence\.durations_h: List should have at most 100 items",
            ),
        ]
    ):
        out.append(CommandCase(f"report-bound-{k}", **_report("buoy", toml), pattern=pat))
    for sec in ("climate", "scatter", "persistence"):
        out.append(
            CommandCase(
                f"report-one-sample-{sec}",
                **_report("one", f"[{sec}]\n"),
                pattern=rf"section '{sec}' needs a series of at least 2 time step\(s\); site 'one' "
                r"has 1",
            )
        )
    out.append(
        CommandCase(
            "report-one-sample-campaign",
            **_report("one", '[campaign]\nnetworks = ["n.toml"]\n', **net),
            pattern=r"section 'campaign' needs a series of at least 2 time step\(s\); site 'one'",
        )
    )
    out.append(
        CommandCase(
            "report-network-overflow",
            **_report(
                "buoy",
                '[campaign]\nnetworks = ["n.toml"]\nstarts = "1996-01-02"\n',
                **{"n.toml": NETWORK.format(duration="1e300")},
            ),
            pattern=r"n\.toml",  # refused by the network's own bounds or as an overflow naming it
        )
    )
    out.append(
        CommandCase(
            "report-fleet-rates-overflow",
            **_report(
                "buoy",
                '[campaign]\nnetworks = ["f.toml"]\nstarts = "1996-01-02"\n',
                **{"f.toml": FLEET.format(rate="1.7e308")},
            ),
            pattern=r"f\.toml",  # refused by the fleet's own bounds or as an overflow naming it
        )
    )
    loop = {"loop": "loop"}
    out += [
        CommandCase(
            "report-out-loop",
            ["report", "buoy", "--config", "{tmp}/r.toml", "--out", "{tmp}/loop/r.html"],
            r"--out .*loop/r\.html: folder: .*loop: cannot be resolved: a symlink loop",
            files={"r.toml": "[data]\n"},
            links=loop,
        ),
        CommandCase(
            "report-tables-loop",
            [
                "report",
                "buoy",
                "--config",
                "{tmp}/r.toml",
                "--out",
                "{tmp}/r.html",
                "--tables",
                "{tmp}/loop",
            ],
            r"--tables: .*loop: cannot be resolved: a symlink loop",
            files={"r.toml": "[data]\n"},
            links=loop,
            slow=True,
        ),
        CommandCase(
            "disk-full-report-html",
            ["report", "buoy", "--config", "{tmp}/r.toml", "--out", "{tmp}/r.html"],
            r"^.*/r\.html: cannot write: no space left on device \(disk full\); the previous file "
            r"is unchanged$",
            files={"r.toml": "[data]\n", "r.html": "<html>the previous report</html>"},
            full_disk=True,
            keep={"r.html": "<html>the previous report</html>"},
        ),
        CommandCase(
            "disk-full-report-xlsx",
            [
                "report",
                "buoy",
                "--config",
                "{tmp}/r.toml",
                "--out",
                "{tmp}/r.pdf",
                "--tables",
                "{tmp}/t.xlsx",
            ],
            r"^.*/r\.pdf: cannot write: no space left on device \(disk full\); nothing was written$",
            files={"r.toml": "[data]\n"},
            full_disk=True,
            slow=True,
        ),
        CommandCase(
            "disk-full-limits",
            ["limits", "barge-hit", "--hoist-speed", "0.3", "--out", "{tmp}/l.csv"],
            r"^.*/l\.csv: cannot write: no space left on device \(disk full\); the previous file "
            r"is unchanged$",
            files={"l.csv": "previous"},
            full_disk=True,
            keep={"l.csv": "previous"},
            slow=True,
        ),
    ]
    return out


def _service(jobs: str, ops: dict[str, str]) -> dict:
    return {
        "argv": ["run-job", "a", "--config", "{tmp}/s.toml"],
        "files": {
            "s.toml": jobs,
            **{f"{k}.toml": OPERATION.format(name=v) for k, v in ops.items()},
        },
    }


def _job(name: str, ops: list[str], out: str = "out", sched: str = "interval_s = 60") -> str:
    listed = ", ".join(f'"{o}.toml"' for o in ops)
    return (
        f'[[job]]\nname = "{name}"\n{sched}\nsite = "buoy"\noperations = [{listed}]\n'
        f'output_dir = "{out}"\n'
    )


def service_cases() -> list[CommandCase]:
    two = {"a": "spool lift", "b": "spool_lift", "c": "Spool Lift", "d": "tow"}
    out = [
        CommandCase(
            "service-names-collide",
            **_service(_job("a", ["a", "b"]), two),
            pattern=r"job\[0\] \('a'\)\.operations\[1\] \(b\.toml\)\.name: operation names "
            r"'spool lift' \(job\[0\] \('a'\)\.operations\[0\] \(a\.toml\)\) and 'spool_lift' both "
            r"name the report file spool_lift\.json/\.html",
        ),
        CommandCase(
            "service-names-collide-case",
            **_service(_job("a", ["a", "c"]), two),
            pattern=r"operation names 'spool lift' .* and 'Spool Lift' both name the report file",
        ),
        CommandCase(
            "service-operation-twice",
            **_service(_job("a", ["d", "d"]), two),
            pattern=r"operation name 'tow', also of job\[0\] \('a'\)\.operations\[0\] \(d\.toml\), "
            r"both name the report file tow\.json",
        ),
        CommandCase(
            "service-shared-output-dir",
            **_service(_job("a", ["a"]) + _job("b", ["d"]), two),
            pattern=r"job\[1\] \('b'\)\.output_dir: .* is also the output folder of job\[0\] \('a'\): "
            r"both jobs would write index\.html there",
        ),
    ]
    for k, (cron, why) in enumerate(
        [
            (
                "0 0 30 2 *",
                r"never fires in the next 8 years: no date has day-of-month '30' in "
                r"month '2'",
            ),
            ("0 0 31 4 *", r"never fires in the next 8 years: no date has day-of-month '31'"),
            ("0 0 31 2,4,6 *", r"never fires in the next 8 years"),
            ("0 0 1 * 1", r"restricts both day-of-month \('1'\) and day-of-week \('1'\)"),
            ("0 0 * * 8", r"'8' is not a day \(0-7, 0 and 7 are Sunday"),
            ("0 0 * * 5-1", r"range '5-1' runs backwards"),
        ]
    ):
        out.append(
            CommandCase(
                f"service-cron-{k}",
                **_service(_job("a", ["a"], sched=f'cron = "{cron}"'), two),
                pattern=rf"job\[0\] \('a'\)\.cron: .*{why}",
            )
        )
    out += [
        CommandCase(
            "service-output-loop",
            **_service(_job("a", ["a"], out="loop/out"), two),
            pattern=r"job\[0\] \('a'\)\.output_dir: .*loop/out: cannot be resolved: a symlink loop",
            links={"loop": "loop"},
        ),
        CommandCase(
            "service-output-root-loop",
            **_service('output_root = "loop"\n' + _job("a", ["a"]), two),
            pattern=r"output_root: .*loop: cannot be resolved: a symlink loop",
            links={"loop": "loop"},
        ),
    ]
    return out


def surface_cases() -> list[CommandCase]:
    return [*report_cases(), *service_cases()]
