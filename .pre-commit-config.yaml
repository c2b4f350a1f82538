# pre-commit install   (then every commit runs these on the changed files)
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.7
    hooks:
      - id: ruff
        args: [--fix]
      - id: ruff-format
  - repo: local
    hooks:
      - id: mypy-ratchet
        name: mypy ratchet
        entry: python .ci/mypy_ratchet.py
        language: system
        pass_filenames: false
        types: [python]
