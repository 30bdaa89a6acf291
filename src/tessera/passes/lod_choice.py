"""`--lod auto` (the default): the displacement LOD measured best for this kind of device.

The right method depends on the device: on llvmpipe every tessellated triangle costs 2-4 us and
a per-pixel march wins; on a GPU tessellation is nearly free and the finest tessellation may cost
no more than the march. `lod_table.json` (shipped beside this module) holds one row per device
class, written by `tessera bench --quality --lod-table FILE` from what it measured: of the LOD
settings it timed, the best PSNR among those within CHOICE_BUDGET of the fastest per-pixel one's
frame time. A class nobody has measured gets the most conservative choice, CONSERVATIVE_LOD (the
method that needs no tessellation at all), marked as not measured.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from pathlib import Path

TABLE_PATH = Path(__file__).with_name("lod_table.json")
TABLE_SCHEMA = "tessera.lod-table/1"
AUTO = "auto"
CONSERVATIVE_LOD = "parallax"
CHOICE_BUDGET = 1.3  # x the cheapest marched setting's frame time (issue 17's target)
DEVICE_CLASSES = ("llvmpipe", "software", "nvidia", "amd", "intel", "apple", "hardware")


def device_class(renderer: str, software: bool = False) -> str:
    """The class of a GL renderer string: llvmpipe, another software rasterizer, or a vendor."""
    name = (renderer or "").lower()
    if "llvmpipe" in name:
        return "llvmpipe"
    if software or any(word in name for word in ("softpipe", "swiftshader", "software")):
        return "software"
    for vendor, words in (("nvidia", ("nvidia", "geforce", "quadro", "tesla", "rtx")),
                          ("amd", ("amd", "radeon", "radv")), ("intel", ("intel",)), ("apple", ("apple",))):
        if any(word in name for word in words):
            return vendor
    return "hardware"


@dataclass(frozen=True)
class LodChoice:
    lod: str
    device_class: str
    measured: bool  # False: nobody measured this class yet; the conservative choice

    def describe(self) -> str:
        how = "measured" if self.measured else "not measured: conservative"
        return f"auto for {self.device_class}, {how}"


def load_table(path: Path = TABLE_PATH) -> dict:
    if not path.exists():
        return {"schema": TABLE_SCHEMA, "rows": {}}
    return json.loads(path.read_text(encoding="utf-8"))


@functools.lru_cache(maxsize=1)
def shipped_table() -> dict:
    """The table tessera ships, read once: `auto` is resolved for every frame it renders."""
    return load_table(TABLE_PATH)


def choose(renderer: str, software: bool = False, table: dict | None = None) -> LodChoice:
    """The LOD `auto` stands for on this renderer."""
    klass = device_class(renderer, software)
    row = (table if table is not None else shipped_table()).get("rows", {}).get(klass)
    if row and row.get("measured") and row.get("lod"):
        return LodChoice(row["lod"], klass, True)
    return LodChoice(CONSERVATIVE_LOD, klass, False)


def best_setting(results: list[dict]) -> str | None:
    """The choice rule on a quality run's results (tessera.quality/1 `results`): the best PSNR
    among the settings within CHOICE_BUDGET of the cheapest marched one's mean frame time (of
    the cheapest of all where none marches)."""
    from tessera.passes.displacement import parse_lod

    # `auto` is a row only to show what the shipped table picks: never a candidate for the table.
    timed = [r for r in results if r["lod"] != AUTO and math.isfinite(r.get("psnr_db", math.nan)) and r.get("frame_ms")]
    if not timed:
        return None
    marched = [r for r in timed if parse_lod(r["lod"]).marches] or timed
    budget = CHOICE_BUDGET * min(r["frame_ms"]["mean"] for r in marched)
    within = [r for r in timed if r["frame_ms"]["mean"] <= budget]
    return max(within, key=lambda r: r["psnr_db"])["lod"]


def table_row(document: dict) -> tuple[str, dict]:
    """The (device class, row) a quality document measured."""
    device = document["device"]
    klass = device_class(device.get("renderer", ""), device.get("software", False))
    results = document["results"]
    return klass, {
        "lod": best_setting(results), "measured": True, "renderer": device.get("renderer"),
        "size": document["settings"]["size"], "views": document["settings"]["views"], "created": document["created"],
        "timing": document["settings"]["timing"], "rule": f"best PSNR within {CHOICE_BUDGET:g}x the cheapest marched setting's mean frame time",
        "candidates": {r["lod"]: {"psnr_db": r["psnr_db"], "frame_ms_mean": r["frame_ms"]["mean"]} for r in results if r["lod"] != AUTO},
    }


def write_row(path: Path, document: dict) -> tuple[str, dict]:
    """Put the row this quality document measured into the table at `path` (others kept)."""
    table = load_table(path)
    klass, row = table_row(document)
    table.setdefault("rows", {})[klass] = row
    table["schema"] = TABLE_SCHEMA
    for other in DEVICE_CLASSES:  # every class has a row: the unmeasured ones say so
        table["rows"].setdefault(other, {"lod": CONSERVATIVE_LOD, "measured": False})
    path.write_text(json.dumps(table, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    shipped_table.cache_clear()  # `path` may be the shipped table itself
    return klass, row
