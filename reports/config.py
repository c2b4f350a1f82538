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
section module declares them as a pydantic model in its ``SPEC``
(:mod:`wxops.reports.sections.registry`), validated here through the one validation layer
(:func:`wxops.weather.validation.validate`), as the network, fleet and service configs are.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wxops.weather.errors import WxopsError
from wxops.weather.validation import Problems, Schema, show, validate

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


class TopOptions(Schema):
    """The report-level keys of REPORT.toml (beside the section tables)."""

    title: str | None = None
    sections: list[str] | None = None  # the order (default: the tables' order)
    dataset: str | None = None
    kind: str | None = None
    start: str | None = None
    end: str | None = None
    summary: bool = True  # the one-page summary in front


_TOP_KEYS = tuple(TopOptions.model_fields)


def _specs():
    from wxops.reports.sections.registry import all_specs

    return all_specs()


def __getattr__(name: str) -> Any:
    # SECTION_KEYS / SECTIONS come from the section registry (each section module's SPEC),
    # computed when first asked for: the registry imports the section modules.
    if name == "SECTION_KEYS":
        return {n: sp.defaults() for n, sp in _specs().items()}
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


def report_problems(messages: list[str], source: str | Path | None) -> Problems:
    """The "N problems in report config FILE:" collector holding ``path: message`` lines.

    (The build adds the site's problems to the config's, so they travel as plain lines.)
    """
    probs = Problems("report config", source)
    for msg in messages:
        probs.add("", msg)
    return probs


def _owner(problem: str) -> str:
    """The section a problem belongs to: the first part of its dotted path."""
    head = problem.split(":", 1)[0].split(".", 1)[0].split("[", 1)[0].strip()
    return head if head in _specs() else ""


def _unknown_keys(data: dict[str, Any], specs: dict, known: str, probs: Problems) -> None:
    """Each key that is neither a section nor a top-level option, named; when no key of the
    file is either, the file is not a report config and its keys (its content) are only
    counted (docs/reliability.md: messages never quote a file that was not recognised)."""
    unknown = [k for k in data if k not in specs and k not in _TOP_KEYS]
    if unknown and len(unknown) == len(data):
        probs.add(
            "(top level)",
            f"none of its {len(data)} keys is a section or an option of a report config "
            f"(known sections: {known})",
        )
        return
    for key in unknown:
        probs.add(key, f"unknown section (known sections: {known})")


def _check_order(order: list[str], specs: dict, known: str, probs: Problems) -> None:
    """Each entry of ``sections`` a known section, listed once (twice would repeat its pages)."""
    for i, s in enumerate(order):
        if s not in specs:
            probs.add(f"sections[{i}]", f"unknown section {show(s)} (known sections: {known})")
        elif s in order[:i]:
            probs.add(
                f"sections[{i}]",
                f"section {show(s)} is listed twice (sections[{order.index(s)}] and "
                f"sections[{i}]): list each section once",
            )


def _section_options(
    name: str, raw: Any, base: Path | None, probs: Problems
) -> dict[str, Any] | None:
    """One section's table validated by its options model; None when it is not a table."""
    sp = _specs()[name]
    if not isinstance(raw, dict):
        probs.add(name, f"expected a table of options ([{name}]) (got {show(raw)})")
        return None
    if sp.options is None:
        for k in raw:
            probs.add(f"{name}.{k}", "unknown option (known: none)")
        return {}
    context = {"base": base}
    model = validate(
        sp.options, raw, what="", where=None, problems=probs, prefix=(name,), context=context
    )
    given = {k: v for k, v in raw.items() if k in sp.options.model_fields}
    values = (
        {k: getattr(model, k) for k in sp.options.model_fields}
        if model is not None
        else {**sp.defaults(), **given}
    )
    for k, v in given.items():  # a list of names (variables, criteria, files) names each once
        if isinstance(v, list) and all(isinstance(x, str) for x in v):
            seen: dict[str, int] = {}
            for i, x in enumerate(v):
                if x in seen:
                    probs.add(
                        f"{name}.{k}[{i}]",
                        f"{show(x)} is listed twice ({name}.{k}[{seen[x]}] and "
                        f"{name}.{k}[{i}]): list each once",
                    )
                    break
                seen[x] = i
    cross = getattr(sp.options, "cross_check", None)
    for sub, msg in cross(values) if cross is not None else []:
        probs.add(f"{name}.{sub}" if sub else name, msg)
    if model is None:  # problems recorded; its valid options are kept (files still checked)
        return {**sp.defaults(), **_valid_fields(sp.options, raw, context)}
    return values


def _valid_fields(model: type[Schema], raw: dict[str, Any], context: dict) -> dict[str, Any]:
    """The options of ``raw`` that are valid on their own (the model as a whole is not)."""
    from typing import Annotated

    from pydantic import TypeAdapter, ValidationError

    out: dict[str, Any] = {}
    for k, v in raw.items():
        f = model.model_fields.get(k)
        if f is None:
            continue
        # a runtime-built annotation: typed Any, as pydantic's own stubs cannot describe it
        ann: Any = Annotated[f.annotation, *f.metadata] if f.metadata else f.annotation
        try:
            out[k] = TypeAdapter(ann).validate_python(v, strict=True, context=context)
        except ValidationError:
            pass
    return out


def parse_config(
    data: dict[str, Any], *, source: str | Path | None = None, strict: bool = True
) -> ReportConfig:
    """Validate a parsed REPORT.toml (dict); ConfigError lists every problem with dotted paths.

    Each section's table is validated by its options model (``SPEC.options``) through
    :func:`wxops.weather.validation.validate`: "N problems in report config FILE:" then one
    ``dotted.path: message`` line per problem, every problem of the file at once.

    With ``strict=False`` (``--keep-going``) the problems are kept in
    ``config.problems`` by section instead, so that the sections without any
    can still render (the others show their problems in place).
    """
    from wxops.weather.paths import resolved

    base = resolved(source, "report config").parent if source else None
    specs = _specs()
    known = ", ".join(specs)
    probs = report_problems([], source)
    _unknown_keys(data, specs, known, probs)
    top_raw = {k: data[k] for k in _TOP_KEYS if k in data}
    top = validate(TopOptions, top_raw, what="", where=None, problems=probs)
    if top is None:  # keep what is valid of the top level (the others are reported)
        valid = {}
        for k, v in top_raw.items():
            one = validate(TopOptions, {k: v}, what="", where=None, problems=Problems("", None))
            if one is not None:
                valid[k] = v
        top = TopOptions.model_validate(valid)
    present = [k for k in data if k in specs]
    order = top.sections or present
    _check_order(order, specs, known, probs)
    sections: list[SectionConfig] = []
    loaded: dict[str, Any] = {}
    for name in [s for s in order if s in specs]:
        opts = _section_options(name, data.get(name, {}), base, probs)
        if opts is None:
            continue
        _load_files(name, opts, loaded, probs.items)
        sections.append(SectionConfig(name, opts))
    if not sections and not probs:
        probs.add("", f"no sections configured: add at least one of {known}")
    unknown = [k for k in data if k not in specs and k not in _TOP_KEYS]
    if probs and (strict or not sections):
        raise probs.error()
    by_section: dict[str, list[str]] = {}
    for msg in probs.items:
        by_section.setdefault(_owner(msg), []).append(msg)
    return ReportConfig(
        title=top.title,
        sections=sections,
        source=Path(source) if source else None,
        dataset=top.dataset,
        kind=top.kind,
        start=top.start,
        end=top.end,
        loaded=loaded,
        problems=by_section,
        unknown=unknown,
        summary=top.summary,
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


def site_problems(
    config: ReportConfig, available: set[str], n_steps: int | None = None, site: str = ""
) -> dict[str, str]:
    """Per section, what a site lacks: ``{"scatter": "needs tz or tp; the site has hs, wind_speed"}``.

    What counts as a need is the section's ``SPEC.needs`` (climate's optional variables
    beyond ``hs`` are not needs: the section shows what the site has) and, when ``n_steps``
    (the time steps of the site's series) is given, its ``SPEC.min_steps`` (a one-sample site
    has no step, no run and no statistics).
    """
    out: dict[str, str] = {}
    have = ", ".join(sorted(available)) or "no variables"
    for sec in config.sections:
        least = _specs()[sec.name].min_steps
        if n_steps is not None and n_steps < least:
            out[sec.name] = (
                f"section {sec.name!r} needs a series of at least {least} time step(s); site "
                f"{site!r} has {n_steps} (in the report's period and dataset)"
            )
            continue
        needs = _section_needs(sec, config)
        missing = [" or ".join(g) for g in needs if not set(g) & available]
        missing = list(dict.fromkeys(missing))
        if missing:
            out[sec.name] = f"section {sec.name!r} needs {', '.join(missing)}; the site has {have}"
    return out
