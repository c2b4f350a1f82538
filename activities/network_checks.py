"""The checks of a network that need the whole graph: names, predecessors, groups, restarts.

After :class:`~wxops.activities.network_parse.NetworkParser` has read every activity,
:func:`resolve_predecessors` finds duplicate names and unknown or self predecessors
(a block name means every activity of the block), :func:`check_groups_and_restarts`
holds back-to-back groups to consecutive chains of continuous activities and restart
targets to ancestors (docs/methods.md 8), and :func:`limit_table_variables` loads each
limit table once for the variables it needs. Problems go to the parser's list, with the
dotted path of the activity.
"""

from __future__ import annotations

from pathlib import Path

from wxops.activities.graph import ancestors
from wxops.activities.network_parse import NetworkParser

__all__ = [
    "check_groups_and_restarts",
    "limit_table_variables",
    "resolve_predecessors",
    "table_variables",
]


def resolve_predecessors(p: NetworkParser) -> dict[str, list[str]]:
    """``{name: predecessors}`` of the expanded activities; problems of names and ``after``.

    Duplicate names (also against repeat blocks), unknown predecessors and an activity
    following itself are reported; the first definition of a duplicate wins.
    """
    seen: dict[str, str] = {}
    for r in p.out:
        if r["name"] is None:
            continue
        if r["name"] in seen:
            p.err(r["path"], r["name"], f"duplicate activity name (also at {seen[r['name']]})")
        seen.setdefault(r["name"], r["path"])
    for b in p.blocks:
        if b in seen:
            p.err(seen[b], b, "duplicate name: a repeat block has the same name")
    preds: dict[str, list[str]] = {}
    for r in p.out:
        if r["name"] is None:
            continue
        dup = r["name"] in preds  # already reported as a duplicate name
        resolved: list[str] = []
        for a in r["after"]:
            if a in p.blocks:
                resolved.extend(p.blocks[a])
            elif a in seen:
                resolved.append(a)
            else:
                p.err(
                    f"{r['path']}.after", r.get("label") or r["name"], f"unknown predecessor {a!r}"
                )
        if r["name"] in resolved and not dup:
            p.err(f"{r['path']}.after", r["name"], "an activity cannot follow itself")
            resolved = [x for x in resolved if x != r["name"]]
        # a duplicate's own predecessors are still checked above; the first definition wins
        preds.setdefault(r["name"], list(dict.fromkeys(resolved)))
    return preds


def check_groups_and_restarts(
    p: NetworkParser, preds: dict[str, list[str]], order: list[str]
) -> None:
    """Groups are consecutive chains of continuous activities; restart targets are ancestors."""
    recs = {r["name"]: r for r in p.out if r["name"] is not None}
    names = set(recs)
    for r in recs.values():  # resolve a repeat cycle's local restart target
        t = r.get("on_timeout")
        if t is not None and r.get("local") and r.get("label"):
            cand = r["name"][: -len(r["label"])] + t
            if cand in names:
                r["on_timeout"] = cand
    for r in recs.values():
        t = r.get("on_timeout")
        if t is None:
            continue
        who = r.get("label") or r["name"]
        if t not in names:
            p.err(f"{r['path']}.on_timeout", who, f"unknown activity {t!r}")
        elif t not in ancestors(preds, r["name"]):
            p.err(
                f"{r['path']}.on_timeout",
                who,
                f"restart target {t!r} is not an ancestor of "
                f"{r['name']!r} (it must finish before it)",
            )
    groups: dict[str, list[str]] = {}
    for n in order:
        g = recs[n].get("group")
        if g is not None:
            if recs[n].get("local"):  # each repeat cycle is its own group
                g = f"{g}@{recs[n]['name'].rsplit('].', 1)[0]}"
            groups.setdefault(g, []).append(n)
    for g, members in groups.items():
        for k, n in enumerate(members):
            r = recs[n]
            who = r.get("label") or n
            if r["mode"] != "continuous":
                p.err(
                    f"{r['path']}.group",
                    who,
                    f"group {r['group']!r}: an interruptible activity "
                    "cannot be a member (a group runs without a pause)",
                )
            if k > 0 and preds[n] != [members[k - 1]]:
                p.err(
                    f"{r['path']}.group",
                    who,
                    f"group {r['group']!r} is not a consecutive chain: "
                    f"{n!r} must follow {members[k - 1]!r} and nothing else",
                )
            if k > 0 and (r.get("max_wait_h") is not None or r.get("on_timeout") is not None):
                p.err(
                    f"{r['path']}.max_wait_h",
                    who,
                    f"group {r['group']!r}: only its first member "
                    "carries max_wait_h / on_timeout (for the group)",
                )
        for n in members[:-1]:
            succ = [m for m in preds if n in preds[m]]
            nxt = members[members.index(n) + 1]
            if any(m != nxt for m in succ):
                r = recs[n]
                p.err(
                    f"{r['path']}.group",
                    r.get("label") or n,
                    f"group {r['group']!r} is not a "
                    f"consecutive chain: {n!r} has successors outside the group",
                )


def table_variables(path: Path) -> frozenset[str]:
    """Variables a limiting-Hs table needs (via :mod:`wxops.operability.limits`)."""
    from wxops.activities.masks import load_table

    return frozenset(load_table(path)[1])


def limit_table_variables(p: NetworkParser) -> dict[Path, frozenset[str]]:
    """Per limit table that exists, the variables it needs (a table that cannot load: a problem)."""
    table_vars: dict[Path, frozenset[str]] = {}
    tables = {
        r["limit_table"]
        for r in p.out
        if r.get("limit_table") is not None and r["limit_table"].is_file()
    }
    for t in sorted(tables):
        try:
            table_vars[t] = table_variables(t)
        except Exception as exc:  # the table module's own error, with our file around it
            who = [r for r in p.out if r.get("limit_table") == t][0]
            p.err(f"{who['path']}.limit_table", who["name"], f"cannot load limit table: {exc}")
    return table_vars
