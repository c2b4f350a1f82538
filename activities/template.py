"""The commented example network that ``wxops network template`` prints (valid as it stands)."""

from __future__ import annotations

__all__ = ["TEMPLATE"]

TEMPLATE = """\
# wxops activity network (RP-H103 8.5.3). Check it:  wxops network check this.toml
# Simulate it:  wxops simulate SITE this.toml --start-months Apr-Sep --by month
name = "Module lift"
contingency_h = 0          # default contingency T_C of every activity [h]
tz = "Europe/Oslo"         # IANA time zone of working hours and closures (default "UTC")
deadline_h = 240           # p_deadline: share of starts done within 240 h (overrides --deadline-h)
wind_profile = { law = "power", exponent = 0.11 }   # wind at height from the 10 m wind;
                           # or { law = "log", z0_m = 0.0002 }; a dataset's own wind_speed_<z>m wins
# description = "..."      # free text; mode = "interruptible" sets every activity's default mode

# Each [[activity]]: name, duration_h (planned T_POP [h], > 0), optional
# contingency_h (T_C), limits, criterion, limit_table, mode, after, and the
# campaign keys below (docs/methods.md 8).
# - limits: on canonical variables (hs, tp, tz, wind_speed, current_speed, ...):
#   <var>_max means x < max, <var>_min means x >= min; all must hold.
# - criterion = "hs <= 1.5 and wind_speed < 12": the language of
#   wxops persistence --criterion (<, <=, >, >=, and, or), ANDed with limits.
# - limit_table = "crane_hs.csv": a limiting-Hs table (period, direction),
#   path relative to this file; heading_deg = 0 for relative directions.
# - mode = "continuous" (default): starts only when the limits hold for the
#   whole T_R = T_POP + T_C, then runs T_POP; "interruptible": works whenever
#   the limits hold until T_POP of work is done. No limits: weather independent.
# - after = ["name", ...]: predecessors (default: the activity before it).
# - daylight = true (sunrise to sunset, astral) or "civil" (dawn to dusk):
#   needs the site's latitude/longitude in the store.
# - hours = "06:00-18:00": local working hours in tz ("18:00-06:00" wraps).
# - closed = ["06-01..08-31", "2027-12-24..2027-12-26"]: closed whole local days.
#   Calendar time is not waiting on weather: it is reported as calendar_h.
# - wind_height_m = 100: the activity's wind limits hold at 100 m.
# - group = "sail-and-lift" on consecutive continuous activities of one chain:
#   one joint window, run back to back without a pause.
# - max_wait_h = 24: give up when no window starts within 24 h of being ready;
#   on_timeout = "restart:<activity>" runs the activities from that ancestor to
#   this one again, restart_delay_h = 12 later (e.g. back to port); max_restarts
#   = 10 (default); without on_timeout a timeout censors the start ("restarts").

[[activity]]
name = "load-out"
duration_h = 12
contingency_h = 6
limits = { wind_speed_max = 15 }

[[activity]]
name = "sea-fastening"
duration_h = 8                  # no limits: done in port whatever the weather
hours = "07:00-19:00"           # but by the day shift only (local time, tz above)
mode = "interruptible"          # works shift by shift
closed = ["12-24..12-26"]       # not over Christmas

[[activity]]
name = "transit"
duration_h = 30
mode = "interruptible"          # waits out storms, continues when hs < 3.5 m
limits = { hs_max = 3.5, wind_speed_max = 20 }

[[activity]]
name = "seabed survey"          # a survey vessel, in parallel from day one
duration_h = 12
mode = "interruptible"
limits = { hs_max = 2.5 }
after = []

[[activity]]
name = "lift"
duration_h = 8
contingency_h = 8
limits = { wind_speed_max = 12, tp_min = 5 }
criterion = "hs <= 2.0"         # inclusive bound, ANDed with the limits
wind_height_m = 100             # crane-hook height: wind limit at 100 m
daylight = true
group = "lift-and-set-down"     # set-down follows without a pause
max_wait_h = 48                 # no window within 48 h: back to port, then transit again
on_timeout = "restart:transit"
restart_delay_h = 12
after = ["transit", "seabed survey"]

[[activity]]
name = "set-down"
duration_h = 4
contingency_h = 4
limits = { hs_max = 2.0 }
group = "lift-and-set-down"

[[activity]]
name = "return"
duration_h = 30
mode = "interruptible"
limits = { hs_max = 4.5 }

# A campaign repeats a cycle: repeat = N with [[activity.steps]] (named
# "block[i].step"), or repeat = N on a single activity ("name[1]".."name[N]").
# [[activity]]
# name = "foundation"
# repeat = 60
#   [[activity.steps]]
#   name = "install"
#   duration_h = 12
#   limits = { hs_max = 2.0 }
"""
