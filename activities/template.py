"""The commented example network that ``wxops network template`` prints (valid as it stands)."""

from __future__ import annotations

__all__ = ["TEMPLATE"]

TEMPLATE = '''\
# wxops activity network (RP-H103 8.5.3). Check it:  wxops network check this.toml
# Simulate it:  wxops simulate SITE this.toml --start-months Apr-Sep --by month
name = "Module lift"
contingency_h = 0          # default contingency T_C of every activity [h]

# Each [[activity]]: name, duration_h (planned T_POP [h], > 0), optional
# contingency_h (T_C), limits, limit_table, mode, after.
# - limits: on canonical variables (hs, tp, tz, wind_speed, current_speed, ...):
#   <var>_max means x < max, <var>_min means x >= min; all must hold.
# - limit_table = "crane_hs.csv": a limiting-Hs table (period, direction),
#   path relative to this file; heading_deg = 0 for relative directions.
# - mode = "continuous" (default): starts only when the limits hold for the
#   whole T_R = T_POP + T_C, then runs T_POP; "interruptible": works whenever
#   the limits hold until T_POP of work is done. No limits: weather independent.
# - after = ["name", ...]: predecessors (default: the activity before it).

[[activity]]
name = "load-out"
duration_h = 12
contingency_h = 6
limits = { wind_speed_max = 15 }

[[activity]]
name = "sea-fastening"
duration_h = 8                  # no limits: done in port whatever the weather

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
limits = { hs_max = 2.0, wind_speed_max = 12, tp_min = 5 }
after = ["transit", "seabed survey"]

[[activity]]
name = "set-down"
duration_h = 4
contingency_h = 4
limits = { hs_max = 2.0 }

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
'''
