"""Which forecast a decision used (docs/methods.md 11): a site holding an ensemble (``ens``) and a
deterministic forecast (``det``) of the same issue times.

Oracles: hand-built archives with known values (the decision, p_exceed and the ensemble mean are
counted by hand below), and the refusals' wording (both names, the dataset and issue)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from forecast_samples import write_netcdf_archive

from wxops.cli import cli

ISSUES = pd.DatetimeIndex(["2026-12-14T06:00", "2026-12-14T18:00"], tz="UTC")
LEADS = np.arange(0, 49)
NOW = "2026-12-14T20:00Z"
OP = (
    'name = "spool lift"\nt_pop_h = 6\np_accept = 0.1\nstart_at = "06:00"\n'
    "[limits.hs]\nop_lim = 2.0\nalpha = 0.8\n"
)  # T_R 12 h: the 18Z issue decides for 2026-12-15 06:00 .. 18:00, leads 12 .. 24


def _ens_values() -> np.ndarray:
    """10 members at 1.3 m; members 0-2 reach 2.5 m at lead 15 (09:00Z): p_exceed 3/10 = 0.3,
    the mean there (3 x 2.5 + 7 x 1.3) / 10 = 1.66 m >= OP_WF 1.6 m."""
    v = np.full((len(ISSUES), 10, LEADS.size), 1.3)
    v[:, :3, 15] = 2.5
    return v


def _store(tmp: Path, *, det: bool = True, ens: bool = True, old: bool = False) -> str:
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    db = tmp / "w.duckdb"
    files = []
    if det:
        p = tmp / "det.nc"
        write_netcdf_archive(
            p,
            np.full((len(ISSUES), 1, LEADS.size), 1.0),
            issues=ISSUES,
            leads_h=LEADS,
            ensemble=False,
            what="hand-built deterministic forecast, 1.0 m",
        )
        files.append((p, "det"))
    if ens:
        p = tmp / "ens.nc"
        write_netcdf_archive(
            p,
            _ens_values(),
            issues=ISSUES,
            leads_h=LEADS,
            ensemble=True,
            what="hand-built ensemble, 10 members",
        )
        files.append((p, "ens"))
    if old:  # an archive that ended long before the decision: it cannot serve
        p = tmp / "old.nc"
        write_netcdf_archive(
            p,
            np.full((1, 1, LEADS.size), 0.5),
            issues=pd.DatetimeIndex(["2026-01-01T00:00"], tz="UTC"),
            leads_h=LEADS,
            ensemble=False,
            what="hand-built old forecast",
        )
        files.append((p, "old"))
    with Store(db) as st:
        for p, name in files:
            ingest_files(st, [p], site="f", kind="forecast", dataset=name, progress=False)
    return str(db)


def _op(tmp: Path, extra: str = "", rule: str | None = None) -> str:
    p = tmp / f"op{len(extra)}{rule or ''}.toml"
    text = (
        OP if rule is None else OP.replace("p_accept = 0.1\n", f'p_accept = 0.1\nrule = "{rule}"\n')
    )
    p.write_text(extra + text)
    return str(p)


def _gonogo(db: str, op: str, *args: str):
    return CliRunner().invoke(cli, ["--db", db, "gonogo", "f", op, "--now", NOW, *args])


@pytest.fixture(scope="module")
def both(tmp_path_factory) -> tuple[Path, str]:
    tmp = tmp_path_factory.mktemp("choice")
    return tmp, _store(tmp)


def test_two_datasets_without_a_name_are_refused_with_their_names(both):
    tmp, db = both
    r = _gonogo(db, _op(tmp))
    assert r.exit_code == 1 and r.output.startswith("error: ") and r.output.count("\n") == 1
    assert "'det' (deterministic" in r.output and "'ens' (ensemble of 10 members" in r.output
    assert "--dataset" in r.output and "forecast_dataset" in r.output


def test_ensemble_decision_names_dataset_and_issue(both):
    tmp, db = both
    r = _gonogo(db, _op(tmp), "--dataset", "ens", "--format", "json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["forecast_dataset"] == "ens" and d["issued"] == "2026-12-14T18:00:00Z"
    assert d["planned_start"] == "2026-12-15T06:00:00Z" and d["rule"] == "both"
    assert d["members"] == 10 and d["p_exceed"] == pytest.approx(0.3)
    assert d["decision"] == "NO-GO" and d["alpha_decision"] == "NO-GO"
    assert d["ensemble_decision"] == "NO-GO"
    # the operation file names it: the same decision without --dataset
    r2 = _gonogo(db, _op(tmp, 'forecast_dataset = "ens"\n'), "--format", "json")
    assert r2.exit_code == 0, r2.output
    assert json.loads(r2.output) == d
    # the table says it too
    t = _gonogo(db, _op(tmp), "--dataset", "ens")
    row = next(ln for ln in t.output.splitlines() if ln.startswith("forecast_dataset"))
    assert row.split()[-1] == "ens"


def test_rule_needing_members_on_a_deterministic_forecast_is_an_error(both):
    tmp, db = both
    for rule in ("both", "ensemble"):
        r = _gonogo(db, _op(tmp, rule=rule), "--dataset", "det")
        assert r.exit_code == 1 and r.output.startswith("error: "), r.output
        assert f"rule '{rule}' needs ensemble members" in r.output
        assert "'det' issued 2026-12-14T18:00:00Z" in r.output and "no quiet fall-back" in r.output
    # the alpha rule on the same forecast decides, and names it: 1.0 m < 1.6 m everywhere
    r = _gonogo(db, _op(tmp, rule="alpha"), "--dataset", "det", "--format", "json")
    d = json.loads(r.output)
    assert r.exit_code == 0 and d["decision"] == "GO" and d["forecast_dataset"] == "det"
    assert d["members"] == 1 and d["p_exceed"] is None


def test_unknown_dataset_named(both):
    tmp, db = both
    r = _gonogo(db, _op(tmp), "--dataset", "nope")
    assert r.exit_code == 1 and "no forecast dataset 'nope'" in r.output
    assert "'det'" in r.output and "'ens'" in r.output


def test_a_dataset_that_cannot_serve_is_no_candidate(tmp_path):
    from wxops.activities.gonogo.store import choose_dataset
    from wxops.weather.errors import DataError
    from wxops.weather.store import Store

    db = _store(tmp_path, ens=False, old=True)
    with Store(db, read_only=True) as st:
        now = pd.Timestamp(NOW)
        assert choose_dataset(st, "f", now) == "det"  # 'old' ended in January
        # before 'det' existed only 'old' holds an issue, and it has ended: refused, both named
        with pytest.raises(DataError, match="'det', 'old'.*none has an issue"):
            choose_dataset(st, "f", pd.Timestamp("2026-06-01T00:00Z"))
        # an issue asked for by time: the dataset that has one then
        assert choose_dataset(st, "f", pd.Timestamp("2026-01-01T12:00Z")) == "old"
    r = _gonogo(db, _op(tmp_path, rule="alpha"), "--format", "json")
    d = json.loads(r.output)
    assert r.exit_code == 0 and d["forecast_dataset"] == "det" and d["decision"] == "GO"


def test_report_section_names_the_forecast_and_refuses_ambiguity(both):
    from wxops.activities.gonogo.operation import load_operation
    from wxops.reports.config import SectionConfig
    from wxops.reports.sections.context import SectionContext
    from wxops.reports.sections.gonogo import build
    from wxops.weather.errors import DataError
    from wxops.weather.store import Store

    tmp, db = both
    op_path = _op(tmp)
    with Store(db, read_only=True) as st:
        ctx = SectionContext(st, "f", pd.DataFrame(), {}, "")
        ctx.extra["loaded"] = {op_path: load_operation(op_path)}
        opts = {"operations": [op_path], "now": NOW}
        with pytest.raises(DataError, match="'det'.*'ens'.*forecast_dataset in \\[gonogo\\]"):
            build(ctx, SectionConfig("gonogo", opts))
        sec = build(ctx, SectionConfig("gonogo", opts | {"forecast_dataset": "ens"}))
    dec = sec.tables[0].frame.iloc[0]
    assert dec["forecast_dataset"] == "ens" and dec["members"] == 10
    assert dec["p_exceed"] == pytest.approx(0.3) and dec["decision"] == "NO-GO"
    assert pd.Timestamp(dec["issued"]) == ISSUES[1]
    assert "forecast 'ens' (ensemble of 10 members) issued 2026-12-14 18:00 UTC" in sec.text[0]


def test_service_records_the_forecast_and_refuses_ambiguity(both, tmp_path):
    from wxops.service.config import load_service_config
    from wxops.service.job import run_job
    from wxops.service.store import history
    from wxops.weather.store import Store

    _, db = both
    (tmp_path / "lift.toml").write_text(OP)
    (tmp_path / "lift_ens.toml").write_text(
        'forecast_dataset = "ens"\n' + OP.replace("spool lift", "lift ens")
    )
    shutil.copy(db, tmp_path / "w.duckdb")  # the service writes its tables: a copy of its own
    cfg = tmp_path / "service.toml"
    cfg.write_text(
        f'db = "{tmp_path / "w.duckdb"}"\n[[job]]\nname = "nightly"\ncron = "0 18 * * *"\n'
        'site = "f"\noperations = ["lift.toml", "lift_ens.toml"]\noutput_dir = "out"\n'
    )
    res = run_job(load_service_config(cfg), "nightly", now=pd.Timestamp(NOW))
    assert res.status == "ok", res.error
    by = {d["operation"]: d for d in res.decisions}
    amb = by["spool lift"]
    assert amb["decision"] == "NO-GO" and amb["reason"].startswith("cannot decide: ")
    assert "'det'" in amb["reason"] and "'ens'" in amb["reason"]
    ens = by["lift ens"]
    assert ens["forecast_dataset"] == "ens" and ens["issued"] == "2026-12-14T18:00:00Z"
    assert ens["p_exceed"] == pytest.approx(0.3) and ens["members"] == 10
    page = (tmp_path / "out" / "lift_ens.html").read_text()
    assert "forecast &#x27;ens&#x27; (ensemble of 10 members)" in page
    index = (tmp_path / "out" / "index.html").read_text()
    assert "<th>forecast</th>" in index and "<td>ens</td>" in index
    with Store(tmp_path / "w.duckdb", read_only=True) as st:
        h = history(st, job="nightly").set_index("operation")
    assert h.loc["lift ens", "forecast_dataset"] == "ens"


def test_candidates_file_exact_and_suffix_checked(both):
    import csv

    tmp, db = both
    out = tmp / "cands.csv"
    r = _gonogo(db, _op(tmp), "--dataset", "ens", "--candidates", str(out))
    assert r.exit_code == 0, r.output
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    # candidates: the planned start 06:00 and every forecast step after it (to 18Z + 48 h)
    assert rows[0]["start"] == "2026-12-15T06:00:00Z" and len(rows) == 37
    # members 0-2 reach 2.5 m at 09:00: every start whose window [t, t + 12 h] holds 09:00
    for row in rows:
        t = pd.Timestamp(row["start"])
        hit = t <= pd.Timestamp("2026-12-15T09:00Z") <= t + pd.Timedelta(hours=12)
        covered = t + pd.Timedelta(hours=12) <= pd.Timestamp("2026-12-16T18:00Z")
        want = 1.0 if not covered else 0.3 if hit else 0.0
        assert float(row["p_exceed"]) == want and repr(want) == row["p_exceed"]
    r = _gonogo(db, _op(tmp), "--dataset", "ens", "--candidates", str(tmp / "c.docx"))
    assert r.exit_code == 1 and "c.docx" in r.output and not (tmp / "c.docx").exists()
