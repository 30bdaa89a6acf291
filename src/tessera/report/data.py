"""Result files as series: one per file, labelled by the device that produced it."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from tessera.bench.schema import load_bench_json
from tessera.errors import TesseraError
from tessera.passes import registry


QUALITY = "quality"
BENCH = "bench"


@dataclass
class Series:
    label: str
    source: Path
    document: dict
    kind: str = BENCH  # BENCH (`tessera bench`) or QUALITY (`tessera bench --quality`)

    @property
    def device(self) -> dict:
        return self.document["device"]

    @property
    def settings(self) -> dict:
        return self.document["settings"]

    def result(self, config: str) -> dict | None:
        return next((r for r in self.document["results"] if r["config"] == config), None)


def load_series(paths) -> list[Series]:
    paths = [Path(p) for p in paths]
    if not paths:
        raise TesseraError("report", "no result files given")
    return label_series([Series("", path, load_bench_json(path)) for path in paths])


def label_series(series: list[Series]) -> list[Series]:
    """Each series labelled by its device's renderer, with the file name where two files share
    a renderer (and a number where the file names agree too), so every label is one file."""
    renderers = Counter(s.device["renderer"] for s in series)
    for s in series:
        renderer = s.device["renderer"]
        s.label = renderer if renderers[renderer] == 1 else f"{renderer} [{s.source.name}]"
    labels = Counter(s.label for s in series)
    for index, s in enumerate(series):  # the same file name twice (different folders)
        if labels[s.label] > 1:
            s.label = f"{s.label} #{index + 1}"
    return series


def config_order(series: list[Series]) -> list[str]:
    """Every configuration in any file, in the order first seen."""
    names: list[str] = []
    for s in series:
        names.extend(r["config"] for r in s.document["results"] if r["config"] not in names)
    return names


def short_name(config: str) -> str:
    """'displacement+lighting' -> 'D+L' for chart axes (each technique's `short` label; a
    technique not loaded here keeps its name); tables keep the full name."""
    if config == "base":
        return config
    return "+".join(registry.short_name(part) for part in config.split("+"))


def techniques_in(configs: list[str]) -> list[str]:
    """The techniques the configurations name, in registry order (unknown ones last)."""
    used = {part for config in configs if config != "base" for part in config.split("+")}
    known = [name for name in registry.names() if name in used]
    return known + sorted(used - set(known))
