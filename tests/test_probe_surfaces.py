"""The probe of issue 23's surfaces (``tests/probe_surfaces.py``) as tests.

Every case must end in a clear error (exit 1, one ``error:`` line naming the file or field and
why, nothing written, the store unchanged) or a right answer. The slow tier runs every case as
the script does (each a forked ``wxops`` with a timeout, C-level stderr and a file size limit
included); the default tier runs a sample of each kind in-process (no FIFO, no size limit).
"""

from __future__ import annotations

import pytest
from probe_surfaces import GOOD, all_probes, build_store, run_probe


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    return build_store(tmp_path_factory.mktemp("probe") / "_base")


def _failures(results: list[dict]) -> list[str]:
    return [
        f"{r['id']}: {r['outcome']} (exit {r['exit']}): {(r['stderr'] or r['stdout'])[:300]}"
        for r in results
        if r["outcome"] not in GOOD
    ]


def test_the_probe_is_large_and_covers_every_kind():
    probes = all_probes()
    assert len(probes) >= 600 and len({p.id for p in probes}) == len(probes)
    kinds = {p.kind for p in probes}
    assert {"forecast archive", "GRIB2", "content echo", "network/fleet check", "grid add"} <= kinds
    assert {"verify", "report config", "generic error", "service config", "disk full"} <= kinds


def test_a_sample_of_every_kind_in_process(base, tmp_path):
    by_kind: dict[str, list] = {}
    for p in all_probes():
        if p.fsize is None and "<fifo>" not in p.files.values() and not p.id.startswith("report-"):
            by_kind.setdefault(p.kind, []).append(p)
    # one of each kind (the default tier's time; the slow tier runs all of them); the report
    # cases that render a whole report (seconds each) are left to the slow tier
    sample = [ps[len(ps) // 2] for ps in by_kind.values()]
    results = [run_probe(p, base, tmp_path, mode="in-process") for p in sample]
    assert len(results) >= 8  # every kind but the full disk (it needs the script) and reports
    assert not _failures(results), "\n".join(_failures(results))


@pytest.mark.slow
def test_every_case_of_the_probe(base, tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    import wxops.cli

    with ThreadPoolExecutor(2) as ex:
        results = list(ex.map(lambda p: run_probe(p, base, tmp_path), all_probes()))
    assert not _failures(results), "\n".join(_failures(results))
