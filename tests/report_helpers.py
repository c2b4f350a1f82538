"""Helpers of the report tests (test_reports*.py); their store and report are session fixtures in
conftest.py (``rstore``, ``report``, ...)."""

from __future__ import annotations


def section_table(report, section: str, name: str):
    """The table ``name`` of the report's section ``section``; fails naming the tables it has."""
    for t in report.section(section).tables:
        if t.name == name:
            return t
    raise AssertionError(
        f"no table {name!r} in {section}: {[t.name for t in report.section(section).tables]}"
    )
