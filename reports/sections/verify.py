"""Verification section: archived forecast decisions replayed against what happened (docs/methods.md 11; RP-H103 8.4).

Config (REPORT.toml)::

    [verify]
    operations = ["operation_ensemble_lift.toml"]   # one verification per operation file
    forecast_dataset = "ens"                        # the archive (default: the operation's, else the only one)
    truth_dataset = "buoy"                          # measured/hindcast: what happened
    truth_kind = "measured"                         # only when the name is ambiguous
    rule = "ensemble"                               # alpha | ensemble | both (default: the operation's)
    p_accept = [0, 0.1, 0.2, 0.3, 0.5]              # swept for the curve (one value: the p_accept used)
    # alpha = [0.6, 0.7, 0.8, 0.9, 1.0]             # or sweep alpha (OP_WF = alpha x OP_LIM)

Per operation: the contingency table, the rates and hours of lost opportunity, the
trade-off curve as a table and a figure. Every number is
:func:`wxops.activities.verify_store.verify_from_store`'s, the library behind
``wxops verify``; this module only lays them out.
"""

from __future__ import annotations

import pandas as pd
from pydantic import Field, field_validator

from wxops.activities.gonogo.analyses import VERIFY
from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots.verify import tradeoff_figure
from wxops.reports.sections.context import SectionContext
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.validation import Schema, files, param_type

__all__ = ["SPEC", "VerifyOptions", "build", "sweeps"]

#: the options' types are the declared parameters' (wxops.activities.gonogo.analyses): the
#: bounds and words of `wxops verify` and of Site.verify (alpha in (0, 1], p_accept in [0, 1])
_FORECAST, _TRUTH, _TRUTH_KIND, _RULE, _ALPHA, _P_ACCEPT = (
    param_type(VERIFY.param(name))
    for name in ("forecast_dataset", "truth_dataset", "truth_kind", "rule", "alpha", "p_accept")
)


class VerifyOptions(Schema):
    """``[verify]`` of REPORT.toml (docs/reports.md)."""

    operations: files("operation")  # type: ignore[valid-type]
    forecast_dataset: _FORECAST | None = None  # type: ignore[valid-type]
    truth_dataset: _TRUTH = Field(  # type: ignore[valid-type]
        description="name the measured/hindcast dataset that says what happened"
    )
    truth_kind: _TRUTH_KIND | None = None  # type: ignore[valid-type]
    rule: _RULE | None = None  # type: ignore[valid-type]
    alpha: _ALPHA | None = None  # type: ignore[valid-type]
    p_accept: _P_ACCEPT | None = None  # type: ignore[valid-type]

    @field_validator("alpha", "p_accept")
    @classmethod
    def _some_value(cls, v: list | None) -> list | None:
        if v is not None and not v:
            raise ValueError("give at least one value, or leave it out")
        return v

    @classmethod
    def cross_check(cls, values: dict) -> list[tuple[str, str]]:
        """Checks across options, run on every table (see ``SectionSpec``)."""
        if values.get("alpha") and values.get("p_accept"):
            return [("", "sweep alpha or p_accept, not both (the curve has one swept value)")]
        return []


SPEC = SectionSpec(
    name="verify",
    title="Decision verification",
    order=65,
    options=VerifyOptions,
    files={"operations": "wxops.activities.gonogo.operation:load_operation"},
    min_steps=0,  # reads forecasts / a grid result, not the site series
)


def sweeps(cfg: SectionConfig) -> dict:
    """The keywords of :func:`verify_from_store` from the section's options (as ``wxops verify`` maps them)."""
    alpha = cfg.get("alpha")
    p = cfg.get("p_accept")
    return {
        "rule": cfg.get("rule"),
        "alpha_grid": tuple(float(a) for a in alpha) if alpha else None,
        "p_grid": tuple(float(x) for x in p) if p and len(p) > 1 else None,
        "p_accept": float(p[0]) if p and len(p) == 1 else None,
    }


def _nan(x) -> float:
    return float("nan") if x is None else float(x)


def _pct(x) -> str:
    return "n/a" if x is None or pd.isna(x) else f"{100 * x:.1f} %"


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The verification section: one replay of the forecast archive per configured operation (docs/methods.md 11)."""
    from wxops.activities.verify import describe
    from wxops.activities.verify_store import verify_from_store

    s = Section("verify", "Decision verification")
    fc = cfg.get("forecast_dataset")
    s.text.append(
        f"Every archived forecast issue of {ctx.site} ({'dataset ' + repr(fc) if fc else 'the forecast dataset each operation names, else the only one'}) "
        f"decided as the go/no-go would have, against what dataset {cfg['truth_dataset']!r} says happened "
        "(docs/methods.md 11). A window is safe when every true value in the closed window [t, t + T_R] stays below "
        "OP_LIM. exceed_rate = GO into an exceedance / all GO; lost_rate = NO-GO on a safe window / all "
        "safe windows; each such NO-GO loses T_R hours. The truth's short gaps are filled as everywhere "
        "(docs/methods.md 1.3); issues whose window the filled truth still misses are left out "
        "(n_no_truth)."
    )
    rows = []
    for path in cfg.get("operations", []):
        op = ctx.extra["loaded"][str(path)]
        v = verify_from_store(
            ctx.store,
            ctx.site,
            op,
            truth_dataset=cfg["truth_dataset"],
            forecast_dataset=fc,
            truth_kind=cfg.get("truth_kind"),
            name_with="forecast_dataset in [verify] of the report config",
            **sweeps(cfg),
        )
        name = v.operation
        rows.append(
            {
                "operation": name,
                "forecast_dataset": v.forecast_dataset,
                "rule": v.rule,
                "t_r_h": v.t_r_h,
                "n_issues": v.n_issues,
                "n_no_truth": v.n_no_truth,
                "exceed_rate": _nan(v.exceed_rate),
                "lost_rate": _nan(v.lost_rate),
                "lost_opportunity_h": v.lost_opportunity_h,
                "lead_h_median": _nan(v.lead_summary()["median"]),
            }
        )
        s.text.append(
            f"{name} (forecast {v.forecast_dataset!r}, rule {v.rule}, T_R {v.t_r_h:g} h): "
            f"{describe(v)}."
        )
        s.tables.append(
            Table(
                f"{name}_contingency",
                f"{name}: decisions against what happened",
                v.table(),
                floatfmt="{:g}",
                note="rows: the decision; columns: the truth over the T_R window.",
            )
        )
        s.tables.append(
            Table(
                f"{name}_curve",
                f"{name}: trade-off over {v.swept}",
                v.curve,
                floatfmt="{:g}",
                formats={"exceed_rate": "{:.1%}", "lost_rate": "{:.1%}"},
                note="exceed_rate: GO into an exceedance / all GO; lost_rate: NO-GO on a safe "
                "window / all safe windows; a dash: no GO (or no safe window).",
            )
        )
        s.figures.append(
            FigureItem(
                f"{name}_tradeoff",
                f"{name}: exceedance risk against lost opportunity",
                tradeoff_figure(
                    v,
                    f"{ctx.site} · {v.n_issues} archived issues · rule "
                    f"{v.rule} · T_R {v.t_r_h:g} h",
                ),
                note=f"one point per {v.swept}; square: the operation as configured "
                f"(exceed_rate {_pct(v.exceed_rate)}, lost_rate {_pct(v.lost_rate)}).",
            )
        )
    s.tables.insert(
        0,
        Table(
            "rates",
            "Rates and lost opportunity",
            pd.DataFrame(rows),
            formats={"exceed_rate": "{:.1%}", "lost_rate": "{:.1%}"},
            floatfmt="{:g}",
            note="a dash: rate undefined (no GO, or no safe window); lost_opportunity_h = "
            "T_R x NO-GO on a safe window.",
        ),
    )
    return s
