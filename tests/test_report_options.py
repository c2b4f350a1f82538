"""Report config options are pydantic models in their section modules, validated through the
one validation layer (issue 11): "N problems in report config FILE:" then ``dotted.path:
message``, every problem at once."""

from __future__ import annotations

from pathlib import Path

import pytest

from wxops.weather.errors import ConfigError

EXAMPLES = Path(__file__).resolve().parents[1] / "data" / "examples"


def _problems(data: dict, tmp_path: Path) -> list[str]:
    from wxops.reports.config import parse_config

    src = tmp_path / "r.toml"
    with pytest.raises(ConfigError) as e:
        parse_config(data, source=src)
    lines = str(e.value).splitlines()
    n = len(lines) - 1
    assert lines[0] == f"{n} problem{'s' if n != 1 else ''} in report config {src}:"
    assert all(ln.startswith("  ") for ln in lines[1:])
    return [ln.strip() for ln in lines[1:]]


def test_unknown_option_names_the_known_ones(tmp_path):
    got = _problems({"persistence": {"thresholds": [1.0]}}, tmp_path)
    assert got == [
        "persistence.thresholds: unknown field (known: criteria, detail, durations_h, "
        "max_gap_h, mode, thresholds_hs_m, weibull)"
    ]


@pytest.mark.parametrize(
    "section, options, line",
    [
        (
            "persistence",
            {"max_gap_h": "6"},
            "persistence.max_gap_h: input should be a valid number (got '6')",
        ),
        (
            "persistence",
            {"durations_h": 24},
            "persistence.durations_h: input should be a valid list (got 24)",
        ),
        (
            "persistence",
            {"criteria": ["hs < 2", 3]},
            "persistence.criteria[1]: input should be a valid string (got 3)",
        ),
        (
            "climate",
            {"diagnostics": 1},
            "climate.diagnostics: input should be a valid boolean (got 1)",
        ),
        (
            "scatter",
            {"hs_bin_m": True},
            "scatter.hs_bin_m: input should be a valid number (got True)",
        ),
        ("scatter", {"limits": [5]}, "scatter.limits[0]: expected a file path (got 5)"),
    ],
)
def test_wrong_type(tmp_path, section, options, line):
    assert _problems({section: options}, tmp_path) == [line]


@pytest.mark.parametrize(
    "section, options, line",
    [
        (
            "persistence",
            {"durations_h": [6, 0]},
            "persistence.durations_h[1]: must be a number in (0, 87660] h (got 0)",
        ),
        (
            "persistence",
            {"max_gap_h": -1},
            "persistence.max_gap_h: must be a number in [0, 87660] h (got -1)",
        ),
        (
            "climate",
            {"return_periods_y": [-10]},
            "climate.return_periods_y[0]: must be a number in (0, 10000] years (got -10)",
        ),
        ("scatter", {"period": "hz"}, "scatter.period: 'hz' is not one of tz, tp"),
        (
            "persistence",
            {"weibull": "MLE"},
            "persistence.weibull: 'MLE' is not one of mle, lsq, censored",
        ),
        ("campaign", {"networks": []}, "campaign.networks: list at least one network file"),
    ],
)
def test_out_of_range(tmp_path, section, options, line):
    assert _problems({section: options}, tmp_path) == [line]


OPERATION = str(EXAMPLES / "operation_ensemble_lift.toml")
_ISO = "must be 'latest' or an ISO 8601 time such as 2020-01-31T06:00Z"


@pytest.mark.parametrize(
    "section, field, name, value, line",
    [
        ("verify", "alpha", "alpha", [0.6, 1.0], None),
        ("verify", "alpha", "alpha", [1e-9], None),
        ("verify", "alpha", "alpha", [0.8, 0.0], "alpha[1]: must be a number in (0, 1] (got 0)"),
        ("verify", "alpha", "alpha", [1.5], "alpha[0]: must be a number in (0, 1] (got 1.5)"),
        ("verify", "p_accept", "p_accept", [0.0, 1.0], None),
        (
            "verify",
            "p_accept",
            "p_accept",
            [-0.1],
            "p_accept[0]: must be a number in [0, 1] (got -0.1)",
        ),
        ("verify", "rule", "rule", "ensemble", None),
        ("verify", "rule", "rule", "vote", "rule: 'vote' is not one of ensemble, alpha, both"),
        ("verify", "truth_kind", "truth_kind", "nrt", None),
        ("verify", "forecast_dataset", "forecast_dataset", "ens", None),
        ("gonogo", "issued", "issued", "latest", None),
        ("gonogo", "issued", "issued", "2004-12-16T12:00Z", None),
        ("gonogo", "issued", "issued", "soon", f"issued: {_ISO}"),
        ("gonogo", "now", "now", "2004-12-16T18:00Z", None),
        ("gonogo", "now", "now", "2004-13-01", "now: " + _ISO.replace("'latest' or ", "")),
        ("gonogo", "start", "start", "tomorrow", "start: " + _ISO.replace("'latest' or ", "")),
        ("gonogo", "forecast_dataset", "dataset", "ens", None),
    ],
)
def test_a_section_takes_what_its_declared_parameter_takes(
    tmp_path, section, field, name, value, line
):
    """The oracle: the declared parameter's own check (what `wxops verify` / `wxops gonogo`
    and Site.verify / Site.gonogo apply) accepts exactly the values the section accepts;
    ``line``: the section's refusal (None: accepted)."""
    from wxops.activities.gonogo.analyses import GONOGO, VERIFY
    from wxops.reports.config import parse_config
    from wxops.weather.analysis import ParamError

    spec = VERIFY if section == "verify" else GONOGO
    try:
        spec.param(name).check(value)
        declared_ok = True
    except ParamError:
        declared_ok = False
    assert declared_ok == (line is None)
    options = {"operations": [OPERATION], field: value}
    if section == "verify":
        options["truth_dataset"] = "buoy"
    if line is None:
        cfg = parse_config({section: options}, source=tmp_path / "r.toml")
        assert cfg.section(section)[field] == value
    else:
        assert _problems({section: options}, tmp_path) == [f"{section}.{line}"]


@pytest.mark.parametrize("bad", [float("inf"), float("-inf"), float("nan")])
def test_non_finite_numbers(tmp_path, bad):
    got = _problems(
        {
            "persistence": {"thresholds_hs_m": [1.0, bad], "max_gap_h": bad},
            "scatter": {"heading_deg": bad},
            "regional": {"result": str(EXAMPLES / "report.toml"), "best": bad},
        },
        tmp_path,
    )
    text = f"must be a finite number (got {bad})"
    assert got == [
        f"persistence.thresholds_hs_m[1]: {text}",
        f"persistence.max_gap_h: {text}",
        f"scatter.heading_deg: {text}",
        f"regional.best: {text}",
    ]


def test_several_problems_at_once_cross_field_included(tmp_path):
    got = _problems(
        {
            "title": ["x"],
            "summary": "yes",
            "persistence": {
                "thresholds_hs_m": [],
                "criteria": [],
                "mode": "exact",
                "detail": ["hs < 2 and fog < 1"],
                "colour": "red",
            },
            "verify": {"alpha": [0.5, 1.5], "p_accept": [0.1], "truth_kind": "guess"},
            "gonogo": {"nrt": "no", "operations": ["missing.toml"]},
        },
        tmp_path,
    )
    want = {
        "title: input should be a valid string (got ['x'])",
        "summary: input should be a valid boolean (got 'yes')",
        "persistence.mode: 'exact' is not one of samples, interpolate",
        "persistence.colour: unknown field (known: criteria, detail, durations_h, max_gap_h, "
        "mode, thresholds_hs_m, weibull)",
        "persistence: give thresholds_hs_m or criteria",  # across fields, beside the others
        "verify.operations: missing: list at least one operation file",
        "verify.truth_dataset: missing: name the measured/hindcast dataset that says what happened",
        "verify.truth_kind: 'guess' is not one of hindcast, measured, nrt",
        "verify.alpha[1]: must be a number in (0, 1] (got 1.5)",
        "verify: sweep alpha or p_accept, not both (the curve has one swept value)",
        "gonogo.nrt: input should be a valid boolean (got 'no')",
        f"gonogo.operations[0]: file {str(tmp_path / 'missing.toml')!r} not found",
    }
    assert want <= set(got)
    assert any(
        g.startswith("persistence.detail[0]: ") and "unknown variable 'fog'" in g for g in got
    )
    assert len(got) == len(want) + 1


def test_valid_options_are_the_models_values(tmp_path):
    """Defaults from the model, paths resolved against the config's folder, numbers as given."""
    from wxops.reports.config import parse_config
    from wxops.reports.sections.persistence import PersistenceOptions

    (tmp_path / "lim.csv").write_text("tz,hs_max\n4,1.0\n8,2.0\n")
    cfg = parse_config(
        {
            "persistence": {"durations_h": [12, 24.5]},
            "scatter": {"limits": ["lim.csv"], "period": "tz"},
        },
        source=tmp_path / "r.toml",
    )
    p = cfg.section("persistence")
    assert p["durations_h"] == [12.0, 24.5]
    for k, f in PersistenceOptions.model_fields.items():
        if k != "durations_h":
            assert p[k] == f.default
    assert cfg.section("scatter")["limits"] == [tmp_path / "lim.csv"]
    assert str(tmp_path / "lim.csv") in cfg.loaded


def test_choice_lists_come_from_weather_choices():
    from typing import get_args

    from wxops.operability.limits import PeriodVar
    from wxops.reports.sections.registry import all_specs
    from wxops.weather import choices

    specs = all_specs()
    assert specs["scatter"].choices["period"] is choices.PERIOD_VARIABLES
    assert get_args(PeriodVar) == choices.PERIOD_VARIABLES
    assert specs["climate"].choices["method"] is choices.EXTREMES_METHODS
    assert specs["verify"].choices == {
        "truth_kind": choices.TRUTH_KINDS,
        "rule": choices.GONOGO_RULES,
    }
    assert specs["persistence"].choices["mode"] is choices.MODES


def test_keep_going_keeps_the_valid_options_of_a_section_with_problems(tmp_path):
    from wxops.reports.config import parse_config

    cfg = parse_config(
        {"data": {}, "persistence": {"durations_h": [6, -1], "mode": "interpolate"}},
        source=tmp_path / "r.toml",
        strict=False,
    )
    assert cfg.problems == {
        "persistence": ["persistence.durations_h[1]: must be a number in (0, 87660] h (got -1)"]
    }
    assert cfg.section("persistence")["mode"] == "interpolate"  # the valid one kept
    assert cfg.section("persistence")["durations_h"] == [6, 12, 24, 48, 72]  # the default
