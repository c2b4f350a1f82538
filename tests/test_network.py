"""Network TOML: parsing, repeat expansion, validation (all problems at once), critical path."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from wxops.activities.graph import critical_path
from wxops.activities.network import Limit, load_network, parse_network
from wxops.activities.template import TEMPLATE
from wxops.weather.errors import ConfigError

EXAMPLES = Path(__file__).resolve().parents[1] / "data" / "examples"


def write(tmp_path: Path, text: str, name: str = "net.toml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_plain_list_is_a_sequence_and_defaults():
    net = parse_network(
        {
            "name": "seq",
            "contingency_h": 2,
            "activity": [
                {"name": "a", "duration_h": 1, "limits": {"hs_max": 2.5, "tp_min": 5}},
                {
                    "name": "b",
                    "duration_h": 2,
                    "contingency_h": 0,
                    "mode": "interruptible",
                    "limits": {"wind_speed_max": 15},
                },
                {"name": "c", "duration_h": 3},
            ],
        }
    )
    a, b, c = net.activities
    assert (a.after, b.after, c.after) == ((), ("a",), ("b",))
    assert a.contingency_h == 2 and b.contingency_h == 0 and a.reference_h == 3
    assert a.limits == (Limit("hs", "<", 2.5), Limit("tp", ">=", 5.0))  # one Limit type (criteria)
    assert not c.weather_dependent and b.mode == "interruptible"
    assert net.variables() == {"hs", "tp", "wind_speed"}


def test_every_problem_at_once_with_file_and_activity(tmp_path):
    p = write(
        tmp_path,
        """
name = "bad"
[[activity]]
name = "a"
duration_h = 0
limits = { hs_max = 2, wave_hieght_max = 3 }
[[activity]]
name = "a"
duration_h = -2
[[activity]]
name = "c"
duration_h = 1
after = ["nope"]
limit_table = "missing.csv"
[[activity]]
name = "d"
duration_h = 1
mode = "sometimes"
""",
    )
    with pytest.raises(ConfigError) as exc:
        load_network(p)
    msg = str(exc.value)
    assert msg.startswith(f"7 problems in network {p}:")
    for part in [
        "activity[1].duration_h ('a'): must be > 0 (got 0)",
        "activity[1].limits.wave_hieght_max ('a'): unknown limit",
        "activity[2].duration_h ('a'): must be > 0 (got -2)",
        "activity[2] ('a'): duplicate activity name (also at activity[1])",
        "activity[3].after ('c'): unknown predecessor 'nope'",
        f"activity[3].limit_table ('c'): limit table '{tmp_path / 'missing.csv'}' does not exist",
        "activity[4].mode ('d'): must be one of continuous, interruptible (got 'sometimes')",
    ]:
        assert part in msg
    assert msg.count(str(p)) == 1  # the header names the file once
    assert len(msg.splitlines()) == 8  # the header, then one problem per line


def test_cycle_is_named():
    with pytest.raises(
        ConfigError, match=r"cycle: (a -> b -> c -> a|b -> c -> a -> b|c -> a -> b -> c)"
    ):
        parse_network(
            {
                "name": "cyc",
                "activity": [
                    {"name": "a", "duration_h": 1, "after": ["c"]},
                    {"name": "b", "duration_h": 1},
                    {"name": "c", "duration_h": 1},
                    {"name": "d", "duration_h": 1, "after": ["a"]},
                ],
            }
        )


def test_repeat_single_and_block():
    net = parse_network(
        {
            "name": "camp",
            "activity": [
                {"name": "mob", "duration_h": 10},
                {"name": "pile", "repeat": 3, "duration_h": 2, "limits": {"hs_max": 2}},
                {
                    "name": "cyc",
                    "repeat": 2,
                    "steps": [
                        {"name": "go", "duration_h": 1},
                        {"name": "work", "duration_h": 4, "limits": {"hs_max": 1.5}},
                        {"name": "check", "duration_h": 1, "after": ["go"]},
                    ],
                },
                {"name": "demob", "duration_h": 5, "after": ["cyc"]},
            ],
        }
    )
    names = [a.name for a in net.activities]
    assert names == [
        "mob",
        "pile[1]",
        "pile[2]",
        "pile[3]",
        "cyc[1].go",
        "cyc[1].work",
        "cyc[1].check",
        "cyc[2].go",
        "cyc[2].work",
        "cyc[2].check",
        "demob",
    ]
    after = {a.name: a.after for a in net.activities}
    assert after["pile[1]"] == ("mob",) and after["pile[3]"] == ("pile[2]",)
    assert after["cyc[1].go"] == (
        "pile[1]",
        "pile[2]",
        "pile[3]",
    )  # a block as predecessor: all of it
    assert after["cyc[1].check"] == ("cyc[1].go",)  # local name, same cycle
    assert after["cyc[2].go"] == ("cyc[1].check",)  # a cycle follows the previous cycle's last step
    assert set(after["demob"]) == {n for n in names if n.startswith("cyc[")}
    # Hand calculation: 10 + 3*2 + cycle (1 + max(4, 1)) ... cyc[1].check ends at 16+1+1 = 18,
    # cyc[2].go follows it: 18 + 1, work ends 23, check 20; demob waits for 23: 28.
    cp = net.critical_path()
    assert cp.total_h == 28.0
    assert cp.path == [
        "mob",
        "pile[1]",
        "pile[2]",
        "pile[3]",
        "cyc[1].go",
        "cyc[1].check",
        "cyc[2].go",
        "cyc[2].work",
        "demob",
    ]


def test_repeat_errors():
    with pytest.raises(ConfigError) as exc:
        parse_network(
            {
                "name": "r",
                "activity": [
                    {"name": "x", "repeat": 0, "duration_h": 1},
                    {"name": "y", "repeat": 2, "steps": [{"name": "s"}]},
                ],
            }
        )
    msg = str(exc.value)
    assert "activity[1].repeat ('x'): must be an integer >= 1 (got 0)" in msg
    assert "activity[2].steps[1].duration_h ('s'): missing" in msg


def test_critical_path_hand_example():
    # a(3) -> b(4) -> d(2); a -> c(6) -> d: critical a, c, d = 11 h; b has 2 h float.
    preds = {"a": [], "b": ["a"], "c": ["a"], "d": ["b", "c"]}
    cp = critical_path(preds, {"a": 3, "b": 4, "c": 6, "d": 2})
    assert cp.total_h == 11.0 and cp.path == ["a", "c", "d"]
    t = cp.table.set_index("activity")
    assert t.loc["b", "float_h"] == 2.0 and t.loc["c", "float_h"] == 0.0
    assert list(t["critical"]) == [True, False, True, True]


def test_template_parses():
    net = parse_network(tomllib.loads(TEMPLATE), source=None)
    assert len(net) == 7 and net.critical_path().total_h == 92.0


def test_examples_are_valid():
    lift = load_network(EXAMPLES / "network_module_lift.toml")
    assert [a.name for a in lift.activities][:3] == ["load-out", "sea-fastening", "transit"]
    assert lift.activity("lift").limit_table == EXAMPLES / "limit_crane_tip.csv"
    assert lift.variables() >= {"hs", "tz", "wind_speed"}
    camp = load_network(EXAMPLES / "network_campaign.toml")
    assert len(camp) == 2 + 60 * 5
    assert camp.critical_path().total_h == 48 + 60 * (3 + 4 + 10 + 6 + 6) + 24


def test_bad_toml_names_file(tmp_path):
    p = write(tmp_path, "name = \n")
    with pytest.raises(ConfigError, match=f"{p}: not valid TOML"):
        load_network(p)
    with pytest.raises(ConfigError, match="cannot read the network file"):
        load_network(tmp_path / "none.toml")


def test_duplicate_still_checked_and_impossible_limits(tmp_path):
    p = write(
        tmp_path,
        """
name = "n"
[[activity]]
name = "a"
duration_h = 2
limits = { hs_max = 0, wind_speed_max = -3, tp_min = 41, tz_min = 0 }
[[activity]]
name = "a"
duration_h = 2
after = ["ghost"]
""",
    )
    with pytest.raises(ConfigError) as exc:
        load_network(p)
    msg = str(exc.value)
    assert msg.startswith(f"5 problems in network {p}:")
    for part in [
        "activity[1].limits.hs_max ('a'): 0 can never hold: hs lies in [0, 30] m",
        "activity[1].limits.wind_speed_max ('a'): -3 can never hold: wind_speed lies in [0, 75] m s-1",
        "activity[1].limits.tp_min ('a'): 41 can never hold: tp lies in [0, 40] s",
        "activity[2] ('a'): duplicate activity name (also at activity[1])",
        "activity[2].after ('a'): unknown predecessor 'ghost'",  # the duplicate's own field
    ]:
        assert part in msg
    assert "tz_min" not in msg  # x >= 0 always holds for a period: allowed


def test_one_limit_type_and_criterion_key():
    from wxops.weather.criteria import Limit as CriteriaLimit
    from wxops.weather.criteria import limits_from_keys

    assert Limit is CriteriaLimit
    net = parse_network(
        {
            "name": "c",
            "activity": [
                {
                    "name": "a",
                    "duration_h": 1,
                    "limits": {"tp_min": 5},
                    "criterion": "hs <= 1.5 and wind_speed < 12",
                }
            ],
        }
    )
    a = net.activities[0]
    assert a.limits == limits_from_keys({"tp_min": 5})[0] == (Limit("tp", ">=", 5.0),)
    assert str(a.criterion) == "hs <= 1.5 and wind_speed < 12" and a.weather_dependent
    assert net.variables() == {"hs", "tp", "wind_speed"}


def test_contradictions_repeat_bound_and_calendar_keys_are_errors():
    with pytest.raises(ConfigError) as exc:
        parse_network(
            {
                "name": "x",
                "tz": "Mars/Olympus",
                "activity": [
                    {"name": "a", "duration_h": 1, "limits": {"hs_max": 1, "hs_min": 3}},
                    {"name": "b", "duration_h": 1, "criterion": "hs <= 2 and hs > 2"},
                    {
                        "name": "c",
                        "duration_h": 1,
                        "criterion": "hs > 5 or tp < 1",
                        "limits": {"hs_max": 4, "tp_min": 3},
                    },
                    {"name": "d", "duration_h": 1, "criterion": "hs < 2 or"},
                    {"name": "e", "repeat": 20_000, "duration_h": 1},
                    {
                        "name": "f",
                        "duration_h": 1,
                        "hours": "6-18",
                        "closed": ["2027-12-26..2027-12-24"],
                        "daylight": "yes",
                    },
                ],
            }
        )
    msg = str(exc.value)
    assert msg.startswith("9 problems in network <network>:")
    for part in [
        "tz: 'Mars/Olympus' is not an IANA time zone name",
        "activity[1].limits ('a'): hs < 1 and hs >= 3 can never hold together: the activity could never start",
        "activity[2].criterion ('b'): criterion 'hs <= 2 and hs > 2' can never hold",
        "activity[3].criterion ('c'): criterion 'hs > 5 or tp < 1' with hs < 4 and tp >= 3 can never hold",
        "activity[4].criterion ('d'): criterion 'hs < 2 or'",
        "activity[5].repeat ('e'): repeat = 20000 expands the network past 10,000 activities",
        "activity[6].hours ('f'): must be \"HH:MM-HH:MM\"",
        "activity[6].closed ('f'): '2027-12-26..2027-12-24' ends before it begins",
        "activity[6].daylight ('f'): must be true, false or \"civil\" (got 'yes')",
    ]:
        assert part in msg, part
    # satisfiable ones pass: an or-branch that fits, equal inclusive bounds
    parse_network(
        {
            "name": "ok",
            "tz": "Europe/Oslo",
            "activity": [
                {
                    "name": "a",
                    "duration_h": 1,
                    "criterion": "hs < 2 or hs > 5",
                    "limits": {"hs_max": 4},
                },
                {"name": "b", "duration_h": 1, "criterion": "2 <= hs <= 2"},
                {
                    "name": "c",
                    "duration_h": 1,
                    "hours": "18:00-06:00",
                    "closed": ["12-20..01-05"],
                    "daylight": "civil",
                },
            ],
        }
    )


def test_group_and_restart_validation_names_every_activity():
    with pytest.raises(ConfigError) as exc:
        parse_network(
            {
                "name": "g",
                "activity": [
                    {"name": "mob", "duration_h": 2},
                    {
                        "name": "sail",
                        "duration_h": 3,
                        "group": "sl",
                        "max_wait_h": 5,
                        "on_timeout": "restart:mob",
                        "limits": {"hs_max": 2},
                    },
                    {
                        "name": "lift",
                        "duration_h": 2,
                        "group": "sl",
                        "mode": "interruptible",
                        "limits": {"hs_max": 1.5},
                    },
                    {"name": "x", "duration_h": 2, "max_wait_h": 3, "on_timeout": "restart:lift2"},
                    {"name": "y", "duration_h": 2, "max_wait_h": 3, "on_timeout": "go"},
                    {"name": "z", "duration_h": 2, "on_timeout": "restart:y", "after": []},
                    {"name": "p", "duration_h": 1, "group": "two", "after": []},
                    {"name": "q", "duration_h": 1, "group": "two", "after": ["p", "mob"]},
                ],
            }
        )
    msg = str(exc.value)
    assert msg.startswith("6 problems in network <network>:")
    for part in [
        "activity[5].on_timeout ('y'): must be \"restart:<activity>\" (got 'go')",
        "activity[6].on_timeout ('z'): needs max_wait_h",
        "activity[4].on_timeout ('x'): unknown activity 'lift2'",
        "activity[6].on_timeout ('z'): restart target 'y' is not an ancestor of 'z'",
        "activity[3].group ('lift'): group 'sl': an interruptible activity cannot be a member",
        "activity[8].group ('q'): group 'two' is not a consecutive chain",
    ]:
        assert part in msg, part
    net = parse_network(
        {
            "name": "g",
            "activity": [
                {"name": "mob", "duration_h": 2},
                {"name": "side", "duration_h": 2, "after": ["mob"]},
                {
                    "name": "sail",
                    "duration_h": 3,
                    "group": "sl",
                    "max_wait_h": 5,
                    "on_timeout": "restart:mob",
                    "limits": {"hs_max": 2},
                    "after": ["mob"],
                },
                {"name": "lift", "duration_h": 2, "group": "sl", "limits": {"hs_max": 1.5}},
                {"name": "down", "duration_h": 2},
            ],
        }
    )
    assert net.groups() == [["sail", "lift"]] and net.rerun("sail") == {"mob", "sail"}
