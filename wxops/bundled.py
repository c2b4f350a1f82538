"""Where the bundled data and example files are, and how the demo ingests them."""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

__all__ = ["data_dir", "examples_dir", "BundledSeries", "BUNDLED"]


def data_dir() -> Path:
    """The bundled ``data/`` folder (series, example configs), installed as ``wxops.data``."""
    # importlib.resources finds the package data in a wheel install and in an editable one alike.
    return Path(str(resources.files("wxops.data")))


def examples_dir() -> Path:
    """``data/examples``: example limit tables, networks, operations, service and report configs."""
    return data_dir() / "examples"


@dataclass(frozen=True)
class BundledSeries:
    """A bundled series and the ingest options it needs."""

    site: str
    files: tuple[str, ...]
    kind: str
    provider: str
    mapping: dict[str, str] = field(default_factory=dict)
    lat: float | None = None
    lon: float | None = None

    def paths(self) -> list[Path]:
        return [data_dir() / f for f in self.files]

    def ingest(self, store: Any) -> list[Any]:
        """Ingest this series into ``store`` with its own options; the ingest reports."""
        from wxops.weather.ingest import ingest_files

        return ingest_files(
            store,
            self.paths(),
            site=self.site,
            kind=self.kind,
            provider=self.provider,
            mapping=self.mapping,
            lat=self.lat,
            lon=self.lon,
            progress=False,
        )


BUNDLED: tuple[BundledSeries, ...] = (
    BundledSeries(
        "nora10",
        ("nora10_NORA_test.txt.gz",),
        "hindcast",
        "MET Norway NORA10",
        mapping={"wind_sea_hs": "HS.1", "swell_hs": "HS.2", "swell_tp": "TP.2"},
    ),
    BundledSeries(
        "ndbc44007",
        ("ndbc44007_A.txt.gz", "ndbc44007_Ar.txt.gz"),
        "measured",
        "NDBC",
        lat=43.525,
        lon=-70.141,
    ),
)
