"""Go/no-go, its verification and decisions on forecasts, declared once (:class:`AnalysisSpec`).

* :data:`GONOGO`: ``wxops gonogo SITE OPERATION`` and ``Site.gonogo()`` (docs/methods.md 11);
* :data:`VERIFY`: ``wxops verify SITE OPERATION`` and ``Site.verify()``, every archived issue
  replayed against the truth (docs/methods.md 11); :data:`FIT_ERRORS` its ``--fit-errors`` mode;
* :data:`DECIDE`: the ``--decide-on`` group of ``wxops simulate`` and ``Site.decide()``, a
  network's start decisions taken on forecasts (docs/methods.md 13).

The CLI's options and the API's keywords (names, bounds, choices, defaults, help) come from
these; what is only one face's (an output file, the Dask workers) stays with the face. The
kernels take a store (or a series and a network) rather than one series: these analyses are
not generic (no ``wxops grid``). Nothing heavy is imported here (``wxops --help`` reads them).
"""

from __future__ import annotations

from typing import Any

from wxops.weather.analyses import MAX_GAP
from wxops.weather.analysis import MAX_HOURS, AnalysisSpec, Param, ParamError
from wxops.weather.choices import GONOGO_RULES, ON_EXCEED, TRUTH_KINDS

__all__ = ["DECIDE", "FIT_ERRORS", "GONOGO", "VERIFY", "decide_params", "verify_params"]

#: the forecast dataset of a go/no-go or a verification, when the site has several
_FORECAST_DATASET = (
    "[default: the operation's forecast_dataset, else the site's only one; several: refused "
    "with their names]."
)

GONOGO = AnalysisSpec(
    name="gonogo",
    title="go/no-go of an operation on a forecast issue (RP-H103 8.6, docs/methods.md 11)",
    params=(
        Param(
            "issued",
            "time",
            "Forecast issue: 'latest' (at or before --now) or an ISO time (the latest issue at "
            "or before it).",
            default="latest",
            choices=("latest",),
            show_default=True,
        ),
        Param(
            "start",
            "time",
            "Planned start (ISO, UTC) [default: the file's planned_start, else now].",
        ),
        Param(
            "now",
            "time",
            "Decision time (ISO, UTC) to replay a past decision [default: the clock].",
        ),
        Param(
            "max_age_h",
            "float",
            "Refuse forecasts older than this [h] (default: the file's, 12).",
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
        ),
        Param(
            "dataset",
            "text",
            "Forecast dataset (provider) to decide on [default: the operation's "
            "forecast_dataset, else the only one that could serve; several: refused with their "
            "names].",
        ),
    ),
    kernel="wxops.activities.gonogo.store:gonogo_from_store",
    keys=(),
    main="decision",
)


def verify_params(params: dict[str, Any]) -> dict[str, Any]:
    """The swept alphas and p_accepts as the kernel takes them: one p_accept value is also the
    headline's (``p_accept``), several are the curve's (``p_grid``)."""
    alphas, ps = params.pop("alpha"), params.pop("p_accept")
    params["alpha_grid"] = None if alphas is None else tuple(alphas)
    params["p_grid"] = tuple(ps) if ps is not None and len(ps) > 1 else None
    params["p_accept"] = ps[0] if ps is not None and len(ps) == 1 else None
    return params


VERIFY = AnalysisSpec(
    name="verify",
    title="archived forecast issues replayed against the truth: contingency table, rates, "
    "lost hours, trade-off curve (docs/methods.md 11)",
    params=(
        Param("forecast_dataset", "text", f"Forecast dataset to verify {_FORECAST_DATASET}"),
        Param(
            "truth_dataset",
            "text",
            "Measured/hindcast dataset that says what happened.",
            required=True,
        ),
        Param(
            "truth_kind",
            "choice",
            "Kind of the truth dataset (when the name is ambiguous).",
            choices=TRUTH_KINDS,
        ),
        Param(
            "rule",
            "choice",
            "Decision rule [default: the operation's; alpha without p_accept].",
            choices=GONOGO_RULES,
        ),
        Param(
            "alpha",
            "floats",
            "Sweep these alpha values, each in (0, 1] (OP_WF = alpha x OP_LIM for every "
            "limit), for the curve.",
            lo=0,
            hi=1,
            lo_open=True,
            metavar="A1,A2,...",
        ),
        Param(
            "p_accept",
            "floats",
            "Sweep these p_accept values in [0, 1] for the curve (one value: also the "
            "headline p_accept).",
            lo=0,
            hi=1,
            metavar="P1,P2,...",
        ),
        MAX_GAP,
    ),
    kernel="wxops.activities.verify_store:verify_from_store",
    keys=("param", "value"),
    main="exceed_rate",
    prepare="wxops.activities.gonogo.analyses:verify_params",
)

#: ``verify --fit-errors``: the forecast error model fitted and stored instead of the replay
FIT_ERRORS = Param(
    "fit_errors",
    "flag",
    "Instead of the replay: fit the forecast error model of docs/methods.md 13 (s0, s1, rho, "
    "bias of ln(forecast/truth)) per limited variable and store it for `simulate --decide-on "
    "synthetic --error fitted`.",
    default=False,
)


def decide_params(params: dict[str, Any]) -> dict[str, Any]:
    """The decision rule (``rule``: a :class:`~wxops.activities.decide.DecisionRule`; ensemble
    when ``p_accept`` is given, else alpha); a synthetic forecast needs its error, an archived
    one takes none. A :class:`ParamError` names what is missing."""
    from wxops.activities.decide import DecisionRule

    p_accept = params.pop("p_accept")
    rule = params["rule"] or ("ensemble" if p_accept is not None else "alpha")
    if rule != "alpha" and p_accept is None and not (params["sweep"] or "").startswith("p_accept"):
        raise ParamError(f"{{rule}} {rule} needs {{p_accept}} P")
    if params["forecasts"] == "synthetic" and params["error"] is None:
        raise ParamError(
            "{forecasts} synthetic needs {error} s0=S,s1=S,rho=R,bias=B (given, or fitted by "
            "wxops verify --fit-errors on an archive; none is invented)"
        )
    if params["forecasts"] != "synthetic" and (params["error"] is not None or params["members"]):
        raise ParamError("{error} and {members} are for {forecasts} synthetic only")
    params["rule"] = DecisionRule(
        rule=rule,
        p_accept=0.0 if p_accept is None else p_accept,
        on_exceed=params.pop("on_exceed"),
        abort_delay_h=params.pop("abort_delay_h"),
        decision_lead_h=params.pop("decision_lead_h"),
    )
    return params


DECIDE = AnalysisSpec(
    name="decide",
    title="a network's start decisions taken on forecasts (docs/methods.md 13)",
    params=(
        Param(
            "forecasts",
            "text",
            "Take every weather-limited start decision on forecasts (docs/methods.md 13): "
            "'synthetic' (drawn from the record with --error) or a forecast dataset of the site.",
            flag="--decide-on",
            metavar="DATASET|synthetic",
        ),
        Param(
            "error",
            "text",
            "Synthetic forecast log error: sd s0 + s1 per day of lead, AR(1) rho in lead, "
            "bias; or 'fitted' (stored by wxops verify --fit-errors). Required with --decide-on "
            "synthetic: none is invented.",
            metavar="s0=S,s1=S,rho=R,bias=B|fitted[:DATASET]",
        ),
        Param(
            "member_error",
            "text",
            "Synthetic ensemble members' own error (default: the same as --error).",
            metavar="s0=S,s1=S,rho=R",
        ),
        Param(
            "issue_every_h",
            "float",
            "Hours between synthetic forecast issues [h] (at 00 UTC and multiples).",
            default=12.0,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            lo_open=True,
            show_default=True,
        ),
        Param(
            "members",
            "int",
            "Synthetic ensemble members (0: a deterministic forecast).",
            default=0,
            lo=0,
            hi=200,
            show_default=True,
        ),
        Param(
            "rule",
            "choice",
            "GO rule: alpha (forecast below alpha x OP_LIM), ensemble (p_exceed <= "
            "--p-accept) or both. Default: ensemble when --p-accept is given, else alpha.",
            choices=GONOGO_RULES,
        ),
        Param(
            "p_accept",
            "float",
            "Acceptable probability of reaching OP_LIM in the window (ensemble rule).",
            lo=0,
            hi=1,
        ),
        Param(
            "on_exceed",
            "choice",
            "After a GO into a true exceedance: abort (ready again after --abort-delay-h) "
            "or continue (counted only).",
            default="abort",
            choices=ON_EXCEED,
            show_default=True,
        ),
        Param(
            "abort_delay_h",
            "float",
            "Hours from an abort to the next ready time [h].",
            default=0.0,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            show_default=True,
        ),
        Param(
            "decision_lead_h",
            "float",
            "Decide at s on the latest forecast issued at or before s minus this [h].",
            default=0.0,
            unit="h",
            lo=0,
            hi=MAX_HOURS,
            show_default=True,
        ),
        Param(
            "realisations",
            "int",
            "Realisations of the synthetic forecasts (each draws new errors).",
            default=1,
            lo=1,
            hi=100_000,
            show_default=True,
        ),
        Param("seed", "int", "Seed.", default=0, lo=0, hi=2**32 - 1, show_default=True),
        Param(
            "sweep",
            "text",
            "The trade-off curve: one run per value (exceedance probability against "
            "P50/P90 duration).",
            metavar="alpha=A:B:STEP|p_accept=A:B:STEP",
        ),
    ),
    kernel="wxops.activities.decide:decide",
    keys=("period",),
    main="p50_h",
    plots={
        "decided": "wxops.api.decide:_decided_plot",
        "tradeoff": "wxops.api.decide:_tradeoff_plot",
    },
    prepare="wxops.activities.gonogo.analyses:decide_params",
)
