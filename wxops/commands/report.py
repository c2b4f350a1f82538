"""``wxops report``: the HTML/PDF report of a site, with its tables as Excel or CSV."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from wxops.context import AppContext, pass_app
from wxops.weather.choices import HTML_FIGURES
from wxops.weather.errors import InputError, WxopsError

__all__ = ["COMMANDS"]

_OUT_SUFFIXES = (".html", ".htm", ".pdf")


@click.command("report")
@click.argument("site")
@click.option(
    "--config",
    "config_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="REPORT.toml naming the sections and their analyses.",
)
@click.option(
    "--out",
    "outs",
    required=True,
    multiple=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Output file, .html or .pdf (repeat for both).",
)
@click.option(
    "--tables",
    "tables",
    type=click.Path(path_type=Path),
    default=None,
    help="Also export every table: FILE.xlsx (one workbook) or a folder (one CSV each).",
)
@click.option(
    "--keep-going",
    is_flag=True,
    help="Render the other sections when one fails (its error shown in place); "
    "the exit status is still 1.",
)
@click.option("--title", default=None, help="Report title [default: the config's, else the site].")
@click.option(
    "--html-figures",
    type=click.Choice(HTML_FIGURES),
    default=None,
    help="HTML figures: png (the PDF's 150 dpi raster, each figure drawn once) or svg "
    "(inline vector, sharp at any zoom; the report takes about 40 % longer) [default: png].",
)
@pass_app
def report(
    app: AppContext,
    site: str,
    config_path: Path,
    outs: tuple[Path, ...],
    tables: Path | None,
    keep_going: bool,
    title: str | None,
    html_figures: str | None,
) -> None:
    """Write the report of SITE: data, climate, scatter/operability, persistence, campaign, go/no-go.

    The HTML is one self-contained file (inline CSS, embedded PNG or SVG plots, no
    network requests); the PDF has the same content on A4 pages (matplotlib's PDF
    backend). A config problem, a missing limit table/network/operation or a
    site lacking a section's variables: exit 1 naming the section and what is
    missing (with --keep-going the other sections are still written).

    \b
    Example:
      wxops demo --out /tmp/demo
      wxops --db /tmp/demo/wxops.duckdb report nora10 \\
          --config data/examples/report.toml --out /tmp/nora10.html --out /tmp/nora10.pdf \\
          --tables /tmp/nora10.xlsx
    """
    from wxops.reports.build import build_report
    from wxops.reports.config import load_config
    from wxops.weather.paths import resolved

    for out in outs:
        if out.suffix.lower() not in _OUT_SUFFIXES:
            raise InputError(f"--out {out}: the file must end in .html or .pdf")
        if not resolved(out.parent, f"--out {out}: folder").is_dir():  # a symlink loop is named
            raise InputError(f"--out {out}: folder {out.parent} does not exist")
    if tables is not None:  # checked before anything is written: a bad --tables leaves no report
        _check_tables(tables)
    if html_figures is not None and not any(o.suffix.lower() in (".html", ".htm") for o in outs):
        raise click.UsageError("--html-figures applies to an .html --out; none is given")
    cfg = load_config(config_path, strict=not keep_going)
    from tqdm import tqdm

    with tqdm(
        total=len(cfg.sections),
        desc="report sections",
        unit="section",
        disable=not sys.stderr.isatty(),
        leave=False,
    ) as bar:
        kinds = tuple(dict.fromkeys("pdf" if o.suffix.lower() == ".pdf" else "html" for o in outs))
        rep = build_report(
            app.store(read_only=True),
            site,
            cfg,
            keep_going=keep_going,
            title=title,
            render=kinds,
            html_figures=html_figures or "png",
            on_section=lambda name, s: (bar.set_postfix_str(name), bar.update(1)),
        )
    from wxops.files import write_file

    try:  # every file through a temporary file renamed into place (wxops.files)
        for out in outs:
            path = write_file(out, rep.pdf() if out.suffix.lower() == ".pdf" else rep.html())
            click.echo(f"wrote {path} ({len(rep.sections)} sections)")
        if tables is not None:
            if tables.suffix.lower() == ".xlsx":
                write_file(tables, rep.excel())
                click.echo(f"wrote {tables} ({len(rep.tables())} tables)")
            else:
                files = _write_csv_folder(tables, rep.csv())
                click.echo(f"wrote {len(files)} CSV files into {tables}")
    finally:
        rep.close()
    failed = rep.failed()
    if failed:
        raise WxopsError(
            f"{len(failed)} section(s) failed and are shown with their error: "
            + "; ".join(f"{s.key}: {s.error.splitlines()[0]}" for s in failed)
        )


def _check_tables(tables: Path) -> None:
    """``--tables``: a .xlsx file in a folder that exists, or a folder (made when missing); a
    symlink loop is named."""
    from wxops.weather.paths import resolved

    resolved(tables, "--tables")
    if tables.suffix.lower() != ".xlsx" and tables.exists() and not tables.is_dir():
        raise InputError(f"--tables {tables}: not a folder (give a folder or a .xlsx file)")
    if tables.suffix.lower() == ".xlsx" and not resolved(tables.parent, "--tables").is_dir():
        raise InputError(f"--tables {tables}: folder {tables.parent} does not exist")


def _write_csv_folder(folder: Path, texts: dict[str, str]) -> list[Path]:
    """Each table's CSV into ``folder`` (created), each file written atomically."""
    from wxops.files import cannot_write, write_file
    from wxops.weather.paths import resolved

    resolved(folder, "--tables")  # a symlink loop is named, not "File exists"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise cannot_write(folder, exc) from None
    if not folder.is_dir():
        raise InputError(f"--tables {folder}: not a folder (give a folder or a .xlsx file)")
    return [write_file(folder / name, text) for name, text in texts.items()]


COMMANDS: list[click.Command] = [report]
