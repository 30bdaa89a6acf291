"""Benchmark configurations: subsets of the four measured techniques, named by their members.

A configuration's name is its techniques joined by "+" in the registry's order
(tessera.passes.TECHNIQUES), so "lighting+displacement" and "displacement+lighting" are the same
configuration, and the empty set is called "base" (the scene with none of the techniques). Text
is always off while timing. `all` and `seed` use the thesis' four techniques; an explicit list may
name any other registered technique too (e.g. `lighting+specular`).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

from tessera.errors import TesseraError
from tessera.passes import BENCH_TECHNIQUES, TECHNIQUES  # plain names: no GL is imported

OVERLAY = "text"  # never on while timing
TIMED_TECHNIQUES = tuple(t for t in TECHNIQUES if t != OVERLAY)
BASE_NAME = "base"

# The thesis' four regimes: the original scene; lighting + shadows + normal maps without
# displacement; displacement with lighting and normal maps but no shadows; all four together.
SEED_CONFIGS = (
    (),
    ("lighting", "shadows", "normalmap"),
    ("displacement", "lighting", "normalmap"),
    BENCH_TECHNIQUES,
)


@dataclass(frozen=True)
class Config:
    name: str
    techniques: frozenset[str]

    @property
    def ordered_techniques(self) -> list[str]:
        return [t for t in TIMED_TECHNIQUES if t in self.techniques]


def config_of(techniques) -> Config:
    chosen = frozenset(techniques)
    unknown = chosen - set(TIMED_TECHNIQUES)
    assert not unknown, unknown
    ordered = [t for t in TIMED_TECHNIQUES if t in chosen]
    return Config("+".join(ordered) if ordered else BASE_NAME, chosen)


def all_configs() -> list[Config]:
    """The 16 subsets: base, then singles, pairs, triples and all four, in canonical order."""
    return [config_of(c) for k in range(len(BENCH_TECHNIQUES) + 1) for c in combinations(BENCH_TECHNIQUES, k)]


def seed_configs() -> list[Config]:
    return [config_of(c) for c in SEED_CONFIGS]


def future_configs() -> list[Config]:
    """The cost of the thesis' future work: the four thesis techniques together, then each of
    specular, pointlights, spotlights and ao added to them alone, then all of them at once."""
    from tessera.passes import FUTURE_TECHNIQUES

    thesis = tuple(BENCH_TECHNIQUES)
    return [config_of(thesis)] + [config_of(thesis + (t,)) for t in FUTURE_TECHNIQUES] + [config_of(thesis + FUTURE_TECHNIQUES)]


def parse_configs(text: str) -> list[Config]:
    """`all`, `seed`, `future`, or a comma-separated list like `base,displacement+lighting`."""
    text = text.strip()
    if text == "all":
        return all_configs()
    if text == "seed":
        return seed_configs()
    if text == "future":
        return future_configs()
    configs: list[Config] = []
    for item in text.split(","):
        config = _parse_one(item.strip())
        if config not in configs:
            configs.append(config)
    return configs


def _parse_one(item: str) -> Config:
    if not item:
        raise TesseraError("--configs", "empty configuration in the list (two commas or a trailing comma?)")
    if item == BASE_NAME:
        return config_of(())
    names = [part.strip() for part in item.split("+")]
    for name in names:
        if name == OVERLAY:
            raise TesseraError("--configs", f"'{OVERLAY}' is always off while timing; choose from "
                               + ", ".join(TIMED_TECHNIQUES))
        if name not in TIMED_TECHNIQUES:
            raise TesseraError("--configs", f"unknown technique {name!r} in {item!r}; use all, seed, "
                               f"{BASE_NAME}, or techniques from {', '.join(TIMED_TECHNIQUES)} joined by '+'")
    if len(set(names)) != len(names):
        raise TesseraError("--configs", f"technique repeated in {item!r}")
    return config_of(names)
