"""Simulating and ranking a campaign declared once (:class:`~wxops.weather.analysis.AnalysisSpec`).

``wxops simulate`` / ``wxops campaign`` (their options), ``Site.simulate()`` /
``Site.campaign()`` (their keywords and checks) and ``wxops grid simulate`` (its options,
the per-site ones refused with :attr:`Param.grid`'s reason) are built from these
(RP-H103 8.5.3; docs/methods.md 6, 8, 9). The plan itself (an activity network or a fleet
file) is the faces' positional argument, passed to the kernels as ``network``; the
parameters both analyses take are declared here once.
"""

from __future__ import annotations

from typing import Any

from wxops.weather.analyses import MAX_GAP
from wxops.weather.analysis import MAX_HOURS, AnalysisSpec, Param
from wxops.weather.choices import CAMPAIGN_BY, GAP_RULES, RANK_BY, SIMULATION_BY

__all__ = ["CAMPAIGN", "SIMULATE", "plan_params"]

STARTS = Param(
    "starts",
    "text",
    "daily (00:00 UTC), hourly (every step), or dates: 2000-05-01,2001-05-01T06.",
    default="daily",
    show_default=True,
)
ALPHA = Param(
    "alpha",
    "text",
    "Alpha factor on the start decision of continuous activities: a table "
    "(os-h101-4-1 .. 4-5, or a file) or a number such as 0.8.",
    metavar="TABLE|NUMBER",
)
STANDARD = Param(
    "standard",
    "text",
    "Which operations an alpha TABLE applies to (weather-restricted by T_R/T_POP): "
    "os-h101-2011 (default: T_R < 96 h and T_POP < 72 h), rp-h103-2010 (T_R < 72 h) or st-n001 "
    "(T_POP < 72 h). A single --alpha number applies to every continuous activity.",
    metavar="NAME",
)
PERTURB = Param(
    "perturb",
    "text",
    "Also repeat on the record plus N(bias, sd) error on hs [m]; report the spread.",
    metavar="sd=M,bias=M,n=N,seed=S",
    grid="repeats the whole simulation N times; run `wxops simulate SITE --perturb` on the "
    "points you want",
)
START_MONTHS = Param(
    "start_months",
    "text",
    "Only starts in these months: Apr-Sep, Nov-Feb, May,Jun or 5-9.",
    metavar="MONTHS",
)
GAPS = Param(
    "gaps",
    "choice",
    "A longer gap is unknown weather: censor the starts that meet it (docs/methods.md 6), "
    "or count missing data as bad weather (unworkable).",
    default="censor",
    choices=GAP_RULES,
    show_default=True,
)
#: the record's starts and gaps, after each analysis' own parameters (as --help lists them)
RECORD = (START_MONTHS, MAX_GAP, GAPS)


def plan_params(params: dict[str, Any]) -> dict[str, Any]:
    """The kernel's keywords: ``alpha`` read (a factor or a table), ``standard`` checked,
    ``perturb`` parsed (:class:`~wxops.activities.perturb.PerturbSpec`)."""
    from wxops.activities.campaign import check_standard, parse_alpha
    from wxops.activities.perturb import parse_perturb

    params["alpha"] = parse_alpha(params["alpha"])
    check_standard(params["standard"])
    if params["perturb"] is not None:
        params["perturb"] = parse_perturb(params["perturb"])
    return params


SIMULATE = AnalysisSpec(
    name="simulate",
    title="activity network simulated from every start (RP-H103 8.5.3, docs/methods.md 6)",
    params=(
        STARTS,
        Param(
            "by",
            "choice",
            "Start period the statistics are grouped by.",
            default="month",
            choices=SIMULATION_BY,
            show_default=True,
        ),
        Param(
            "deadline_h",
            "float",
            "Also give the probability of completing within this many hours [h] (the "
            "network file's own deadline_h overrides it).",
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
        ),
        ALPHA,
        STANDARD,
        PERTURB,
        Param(
            "schedule",
            "text",
            "Probabilistic schedule: one start per record year on this day (00:00 UTC); "
            "per activity P10/P50/P90 start and end, as hours and as dates for YYYY-MM-DD "
            "(a planned start), or for the next MM-DD (replaces --starts).",
            metavar="[YYYY-]MM-DD",
            grid="a schedule is a table of activities for one site, not a value per point; "
            "run `wxops simulate SITE --schedule` at a point",
        ),
        *RECORD,
    ),
    kernel="wxops.activities.campaign:simulation_table",
    keys=("period",),
    main="p50_h",
    prepare="wxops.activities.analyses:plan_params",
)

CAMPAIGN = AnalysisSpec(
    name="campaign",
    title="start periods of a campaign ranked best first (RP-H103 8.5.3, docs/methods.md 6, 9)",
    params=(
        Param(
            "by",
            "choice",
            "Rank start weeks or start months.",
            default="month",
            choices=CAMPAIGN_BY,
            show_default=True,
        ),
        STARTS,
        ALPHA,
        STANDARD,
        PERTURB,
        Param(
            "rank_by",
            "choice",
            "Rank by P50 or P90 duration, or (fleet files) P50/P90 cost.",
            default="p50",
            choices=RANK_BY,
            show_default=True,
        ),
        Param(
            "compare",
            "text",
            "Compare NETWORK.toml (A) with B (fleets or networks) start by start: only starts "
            "uncensored in both; percentiles of the per-start differences A - B and the share of "
            "starts where A is faster / cheaper.",
            metavar="B.toml",
        ),
        *RECORD,
    ),
    kernel="wxops.activities.campaign:campaign_table",
    keys=("period",),
    main="rank",
    prepare="wxops.activities.analyses:plan_params",
)
