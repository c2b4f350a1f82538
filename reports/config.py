"""REPORT.toml: which sections a report has and the analyses each one shows.

Example (the full one is ``data/examples/report.toml``)::

    title = "NORA10 operability report"
    sections = ["data", "climate", "scatter"]     # optional: order (default: the tables' order)
    summary = true                # the one-page summary in front (default true)

    [data]
    [climate]
    variables = ["hs", "wind_speed"]
    return_periods_y = [1, 10, 25]
    [scatter]
    period = "tp"                 # tz | tp
    limits = ["limit_crane_tip.csv"]
    [persistence]
    thresholds_hs_m = [1.0, 1.5, 2.0, 2.5]
    durations_h = [6, 12, 24, 48]
    [campaign]
    networks = ["network.toml"]
    [gonogo]
    operations = ["lift.toml"]

Relative paths are against the config file's folder. :func:`parse_config`
lists EVERY problem at once with its dotted path (``scatter.limits[1]``):
unknown sections and keys, wrong types, missing limit-table / network /
operation files, files that do not validate. :func:`site_problems` checks a
site's variables against what each section needs.

The sections, their options, defaults and choice lists are not listed here: each
section module declares them in its ``SPEC`` (:mod:`wxops.reports.sections.registry`).
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wxops.weather.errors import WxopsError
from wxops.weather.validation import Problems, show

# SECTIONS and SECTION_KEYS are module attributes computed on first use (__getattr__)
__all__ = [
    "SECTIONS",  # noqa: F822
    "SECTION_KEYS",  # noqa: F822
    "ReportConfig",
    "SectionConfig",
    "load_config",
    "parse_config",
    "site_problems",
]

_TOP_KEYS = {
    "title": "str",
    "sections": "list[str]",
    "dataset": "str",
    "kind": "str",
    "start": "str",
    "end": "str",
    "summary": "bool",
}


def _specs():
    from wxops.reports.sections.registry import all_specs

    return all_specs()


def __getattr__(name: str) -> Any:
    # SECTION_KEYS / SECTIONS come from the section registry (each section module's SPEC),
    # computed when first asked for: the registry imports the section modules.
    if name == "SECTION_KEYS":
        return {n: dict(sp.options) for n, sp in _specs().items()}
    if name == "SECTIONS":
        return tuple(_specs())
    raise AttributeError(name)


@dataclass
class SectionConfig:
    """One configured section: its name and validated options (paths resolved)."""

    name: str
    options: dict[str, Any]

    def __getitem__(self, key: str) -> Any:
        return self.options[key]

    def get(self, key: str, default: Any = None) -> Any:
        v = self.options.get(key)
        return default if v is None else v


@dataclass
class ReportConfig:
    """A validated report configuration."""

    title: str | None
    sections: list[SectionConfig]
    source: Path | None = None
    dataset: str | None = None
    kind: str | None = None
    start: str | None = None
    end: str | None = None
    loaded: dict[str, Any] = field(default_factory=dict)  # parsed files: path -> object
    #: problems kept (``strict=False``): section name -> messages; unknown sections under
    #: their own name (see ``unknown``); report-level ones under ``""``
    problems: dict[str, list[str]] = field(default_factory=dict)
    unknown: list[str] = field(default_factory=list)
    summary: bool = True  # the one-page summary in front of the sections

    def section(self, name: str) -> SectionConfig:
        for s in self.sections:
            if s.name == name:
                return s
        raise KeyError(name)

    def names(self) -> list[str]:
        return [s.name for s in self.sections]


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check(kind: str, v: Any, where: str, base: Path | None, problems: list[str]) -> Any:
    """Validate one value against a type description; returns it (paths resolved)."""
    if kind.startswith("list["):
        inner = kind[5:-1]
        if not isinstance(v, list):
            problems.append(f"{where}: expected a list of {inner}, got {type(v).__name__}")
            return None
        return [_check(inner, x, f"{where}[{i}]", base, problems) for i, x in enumerate(v)]
    if kind == "str":
        if not isinstance(v, str):
            problems.append(f"{where}: expected text (got {show(v)})")
        return v
    if kind == "bool":
        if not isinstance(v, bool):
            problems.append(f"{where}: expected true or false (got {show(v)})")
        return v
    if kind == "path":
        if not isinstance(v, str):
            problems.append(f"{where}: expected a file path (got {show(v)})")
            return v
        p = Path(v) if base is None or Path(v).is_absolute() else base / v
        if not p.is_file():
            problems.append(f"{where}: file {str(p)!r} not found")
        return p
    ok = _num(v) and (
        (kind == "num") or (kind == "num>0" and v > 0) or (kind == "num>=0" and v >= 0)
    )
    if not ok:
        problems.append(f"{where}: expected a number{kind[3:] and ' ' + kind[3:]} (got {show(v)})")
    return v


def _load_files(
    name: str, opts: dict[str, Any], loaded: dict[str, Any], problems: list[str]
) -> None:
    """Parse the files a section lists (its SPEC.files: limit tables, networks, operations)."""
    for key, target in _specs()[name].files.items():
        mod, func = target.split(":")
        loader = getattr(importlib.import_module(mod), func)
        for i, p in enumerate(opts.get(key) or []):
            if not isinstance(p, Path) or not p.is_file():
                continue  # already reported as missing
            try:
                loaded[str(p)] = loader(p)
            except WxopsError as exc:
                # a nested file's own "N problems in ..." block, indented under this path
                problems.append(f"{name}.{key}[{i}]: " + str(exc).replace("\n", "\n    "))


def check_criteria(opts: dict[str, Any], problems: list[str]) -> None:
    """Criteria that do not parse or name an unknown variable (the parser's message, dotted path)."""
    from wxops.weather.criteria import parse_criterion

    for key in ("criteria", "detail"):
        for i, c in enumerate(opts.get(key) or []):
            if isinstance(c, str):
                try:
                    parse_criterion(c)
                except WxopsError as exc:
                    problems.append(f"persistence.{key}[{i}]: {exc}")


def report_problems(messages: list[str], source: str | Path | None) -> Problems:
    """The "N problems in report config FILE:" collector holding ``path: message`` lines.

    Section checks (``SPEC.check``) append whole ``"name.key: message"`` strings to a list,
    so the registry's interface stays a plain list; they are moved into :class:`Problems` here.
    """
    probs = Problems("report config", source)
    for msg in messages:
        probs.add("", msg)
    return probs


def _owner(problem: str) -> str:
    """The section a problem belongs to: the first part of its dotted path."""
    head = problem.split(":", 1)[0].split(".", 1)[0].split("[", 1)[0].strip()
    return head if head in _specs() else ""


def parse_config(
    data: dict[str, Any], *, source: str | Path | None = None, strict: bool = True
) -> ReportConfig:
    """Validate a parsed REPORT.toml (dict); ConfigError lists every problem with dotted paths.

    With ``strict=False`` (``--keep-going``) the problems are kept in
    ``config.problems`` by section instead, so that the sections without any
    can still render (the others show their problems in place).
    """
    base = Path(source).resolve().parent if source else None
    specs = _specs()
    known = ", ".join(specs)
    problems: list[str] = []
    for key in data:
        if key not in specs and key not in _TOP_KEYS:
            problems.append(f"{key}: unknown section (known sections: {known})")
    top = {k: _check(t, data[k], k, base, problems) for k, t in _TOP_KEYS.items() if k in data}
    present = [k for k in data if k in specs]
    order = top.get("sections") or present
    for i, s in enumerate(order or []):
        if s not in specs:
            problems.append(f"sections[{i}]: unknown section {show(s)} (known sections: {known})")
    sections: list[SectionConfig] = []
    loaded: dict[str, Any] = {}
    for name in [s for s in (order or []) if s in specs]:
        sp = specs[name]
        raw = data.get(name, {})
        if not isinstance(raw, dict):
            problems.append(f"{name}: expected a table of options ([{name}]) (got {show(raw)})")
            continue
        opts: dict[str, Any] = {}
        for k, v in raw.items():
            if k not in sp.options:
                problems.append(
                    f"{name}.{k}: unknown option (known: {', '.join(sp.options) or 'none'})"
                )
                continue
            opts[k] = _check(sp.options[k][0], v, f"{name}.{k}", base, problems)
            choices = sp.choices.get(k)
            if choices and isinstance(v, str) and v not in choices:
                problems.append(f"{name}.{k}: {show(v)} is not one of {', '.join(choices)}")
        for k, (_, default) in sp.options.items():
            opts.setdefault(k, default)
        for k, msg in sp.required.items():
            if not opts.get(k):
                problems.append(f"{name}.{k}: missing: {msg}")
        if sp.check is not None:
            sp.check(opts, problems)
        _load_files(name, opts, loaded, problems)
        sections.append(SectionConfig(name, opts))
    if not sections and not problems:
        problems.append(f"no sections configured: add at least one of {known}")
    unknown = [k for k in data if k not in specs and k not in _TOP_KEYS]
    if problems and (strict or not sections):
        raise report_problems(problems, source).error()
    by_section: dict[str, list[str]] = {}
    for msg in problems:
        by_section.setdefault(_owner(msg), []).append(msg)
    return ReportConfig(
        title=top.get("title") if isinstance(top.get("title"), str) else None,
        sections=sections,
        source=Path(source) if source else None,
        dataset=top.get("dataset"),
        kind=top.get("kind"),
        start=top.get("start"),
        end=top.get("end"),
        loaded=loaded,
        problems=by_section,
        unknown=unknown,
        summary=top.get("summary", True) is not False,
    )


def load_config(path: str | Path, *, strict: bool = True) -> ReportConfig:
    """Read and validate a REPORT.toml file (ConfigError naming the file); see :func:`parse_config`."""
    from wxops.weather.tomlfile import read_toml

    p = Path(path)
    return parse_config(read_toml(p, "report config"), source=p, strict=strict)


def _section_needs(sec: SectionConfig, config: ReportConfig) -> list[list[str]]:
    """Variables a section needs, as a list of alternatives groups (one of each group)."""
    sp = _specs()[sec.name]
    return sp.needs(sec, config) if sp.needs is not None else []


def site_problems(config: ReportConfig, available: set[str]) -> dict[str, str]:
    """Per section, what a site lacks: ``{"scatter": "needs tz or tp; the site has hs, wind_speed"}``.

    What counts as a need is the section's ``SPEC.needs`` (climate's optional variables
    beyond ``hs`` are not needs: the section shows what the site has).
    """
    out: dict[str, str] = {}
    have = ", ".join(sorted(available)) or "no variables"
    for sec in config.sections:
        needs = _section_needs(sec, config)
        missing = [" or ".join(g) for g in needs if not set(g) & available]
        missing = list(dict.fromkeys(missing))
        if missing:
            out[sec.name] = f"section {sec.name!r} needs {', '.join(missing)}; the site has {have}"
    return out
