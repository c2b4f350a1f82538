"""Column sets of the tidy persistence table (:func:`wxops.weather.persistence.tidy`).

One definition for the CLI's ``persistence --view`` sets and the report's persistence table.
Light on purpose (no pandas): the CLI builds its ``--view`` choice from :data:`VIEWS` at start-up.
"""

from __future__ import annotations

__all__ = ["VIEWS", "REPORT_COLUMNS"]

#: columns of each ``persistence --view`` (the table and the CSV; the JSON always has every key);
#: ``functions`` is a table of its own (:func:`wxops.weather.persistence.tidy_functions`)
VIEWS: dict[str, tuple[str, ...]] = {
    "main": (
        "criterion",
        "period",
        "Ttot_h",
        "Nc",
        "Ns",
        "tau_c_h",
        "tau_s_h",
        "Tc_h",
        "Ts_h",
        "censored_calm",
        "censored_storm",
        "wc_scale_h",
        "wc_shape",
        "wc_ks",
        "wc_supported",
        "note",
    ),
    "fits": (
        "criterion",
        "period",
        "Nc",
        "censored_calm",
        "wc_method",
        "wc_scale_h",
        "wc_shape",
        "wc_ks",
        "wc_ks_critical",
        "wc_supported",
        "tau_c_h",
        "tau_c_weibull_h",
        "Ns",
        "censored_storm",
        "ws_scale_h",
        "ws_shape",
        "ws_ks",
        "tau_s_h",
        "tau_s_weibull_h",
    ),
    "approx": (
        "criterion",
        "period",
        "p_calm",
        "Nc",
        "tau_c_h",
        "tau_c_weibull_h",
        "tau_c_fhs_h",
        "tau_c_graham_ns_h",
        "graham_A_h",
        "graham_beta",
        "tau_c_graham_h",
    ),
    "spread": (
        "criterion",
        "period",
        "n_years",
        "tau_c_h",
        "tau_c_h_p10",
        "tau_c_h_p50",
        "tau_c_h_p90",
        "Nc",
        "Nc_p10",
        "Nc_p50",
        "Nc_p90",
        "p_calm",
        "p_calm_p10",
        "p_calm_p50",
        "p_calm_p90",
    ),
    "functions": (),  # a table of its own: wxops.weather.persistence.tidy_functions
}

#: the report's one persistence table: the main statistics of RP-H103 8.5.2, the headline
#: approximations of 8.5.2.4 and the spread of tau_c across years
REPORT_COLUMNS: tuple[str, ...] = (
    *(c for c in VIEWS["main"] if c not in ("period", "wc_supported", "note")),
    "tau_c_weibull_h",
    "p_calm",
    "tau_c_fhs_h",
    "tau_c_graham_h",
    "tau_c_h_p10",
    "tau_c_h_p50",
    "tau_c_h_p90",
    "note",
)
