"""Synthetic-record section: the generator's check against the record (docs/methods.md 14).

``[synth] dataset = "NAME"``: a synthetic dataset of the site (``wxops synth run``); the section
shows the score per group, the statistics that fail, and one figure per group.
"""

from __future__ import annotations

from functools import partial

from pydantic import Field

from wxops.reports.cells import count_text
from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots.synth import check_group_figure
from wxops.reports.sections.context import SectionContext
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.choices import SYNTH_GROUPS
from wxops.weather.validation import Schema

__all__ = ["SPEC", "build"]


class SynthOptions(Schema):
    """``[synth]`` of REPORT.toml: the synthetic dataset to check."""

    dataset: str = Field(description="the synthetic dataset to check (wxops synth run)")


SPEC = SectionSpec(name="synth", title="Synthetic record", order=75, options=SynthOptions)


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The check of a synthetic dataset: score per group, failing statistics, figures."""
    from wxops.weather.synth.site import check_site

    res = check_site(ctx.store, ctx.site, cfg["dataset"])
    m = res.meta
    s = Section("synth", "Synthetic record")
    s.text = [
        f"Synthetic dataset {m['dataset']!r}: {m['years']} years from model {m['model_id']} "
        f"(seed {m['seed']}), checked against {m['record']} ({m['record_years']} years) by the "
        f"Monte Carlo test of docs/methods.md 14: {count_text(res.n_blocks, 'block')} of the record's length; a "
        "statistic passes when the record's value lies between the 5 % and 95 % quantiles of "
        f"the blocks' values. Score: {res.score:.1%} of {len(res.table)} statistics pass.",
        f"Hs thresholds of the persistence and window statistics: "
        f"{', '.join(f'{t:g}' for t in res.thresholds)} m.",
    ]
    s.results = {"synth_score": res.score, "synth_blocks": res.n_blocks}
    failed = res.table[~res.table["passed"]]
    s.tables = [
        Table("groups", "Score per group of statistics", res.groups, floatfmt="{:.3g}"),
        Table(
            "failed",
            "Statistics outside the blocks' 5-95 % band",
            failed,
            floatfmt="{:.4g}",
            note="q05, q50, q95: quantiles of the statistic across the synthetic blocks.",
        ),
        Table("statistics", "Every statistic", res.table, floatfmt="{:.4g}", export_only=True),
    ]
    caption = (
        f"{ctx.site}: {m['dataset']} against {m['record']}; {count_text(res.n_blocks, 'block')}"
    )
    s.figures = [
        FigureItem(
            f"check_{g}",
            f"Check: {g}",
            partial(check_group_figure, res.table, res.blocks, g, caption),
        )
        for g in SYNTH_GROUPS
    ]
    return s
