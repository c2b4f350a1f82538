"""Every canonical variable has a samples column made by a migration (frozen lists)."""

from __future__ import annotations

from wxops.weather.schema import MIGRATED_VARIABLES
from wxops.weather.store import Store
from wxops.weather.variables import CANONICAL


def test_every_variable_has_a_migrated_column(tmp_path):
    # a variable added to the registry needs a migration of its own that adds its column
    assert set(CANONICAL) == set(MIGRATED_VARIABLES)
    with Store(tmp_path / "s.duckdb") as s:
        cols = {r[0] for r in s.con.execute("DESCRIBE samples").fetchall()}
    assert set(CANONICAL) <= cols
