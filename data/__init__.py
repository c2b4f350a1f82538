"""Bundled real series and example configuration files (package data of ``wxops``).

Read them through :func:`wxops.bundled.data_dir` / :func:`wxops.bundled.examples_dir`, which
resolve this package with :mod:`importlib.resources`, so they work from a wheel as from a checkout.
"""
