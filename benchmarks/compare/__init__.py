"""Side-by-side benchmarks against the peers (issues 11 and 25), one script per comparison.

Each prints its ratios ``peer time / wxops time`` measured in one run, beside the numbers it
checks equal: ``extremes`` (pyextremes, metocean-stats, virocon, scipy), ``grid`` (a plain
per-point loop over xarray), ``ingest`` (DuckDB without the sample key), ``metocean``
(metocean-stats' window table), ``orbit`` (ORBIT's vessel delays) and ``startup`` (a process
against ``wxops --version`` plus the in-process time). Run one from the repository root:
``python benchmarks/compare/NAME.py`` (the peers come from the ``compare`` extra).
"""
