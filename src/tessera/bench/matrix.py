"""Benchmark configurations: subsets of the registered techniques, named by their members.

A configuration's name is its techniques joined by "+" in the registry's order
(tessera.passes.registry), so "lighting+displacement" and "displacement+lighting" are the same
configuration, and the empty set is called "base" (the scene with none of the techniques).
Overlays (the text HUD) are always off while timing. `all` and `seed` use the thesis' four
techniques; `future` adds each other technique (the thesis' future work, and any user's
technique) to the four, then all of them at once; an explicit list may name any registered
technique (e.g. `lighting+ao`). Nothing here names a technique: the registry says which are the
thesis', which are added, which never run while timing.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

from tessera.errors import TesseraError
from tessera.passes import registry

BASE_NAME = "base"


def timed_techniques() -> tuple[str, ...]:
    return registry.timed_techniques()


@dataclass(frozen=True)
class Config:
    name: str
    techniques: frozenset[str]

    @property
    def ordered_techniques(self) -> list[str]:
        return [t for t in timed_techniques() if t in self.techniques]


def config_of(techniques) -> Config:
    chosen = frozenset(techniques)
    timed = timed_techniques()
    unknown = chosen - set(timed)
    assert not unknown, unknown
    ordered = [t for t in timed if t in chosen]
    return Config("+".join(ordered) if ordered else BASE_NAME, chosen)


def all_configs() -> list[Config]:
    """The 16 subsets: base, then singles, pairs, triples and all four, in canonical order."""
    thesis = registry.thesis_techniques()
    return [config_of(c) for k in range(len(thesis) + 1) for c in combinations(thesis, k)]


def seed_configs() -> list[Config]:
    return [config_of(c) for c in registry.THESIS_REGIMES]


def future_configs() -> list[Config]:
    """What each added technique costs: the thesis' four together, then each added technique
    (the thesis' future work, then users' techniques, in registry order) on top of
    them alone, then all of them at once."""
    thesis = registry.thesis_techniques()
    added = registry.added_techniques()
    return [config_of(thesis)] + [config_of(thesis + (t,)) for t in added] + [config_of(thesis + added)]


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
    timed = timed_techniques()
    for name in names:
        if name in registry.overlays():
            raise TesseraError("--configs", f"'{name}' is always off while timing; choose from " + ", ".join(timed))
        if name not in timed:
            raise TesseraError("--configs", f"unknown technique {name!r} in {item!r}; use all, seed, future, "
                               f"{BASE_NAME}, or techniques from {', '.join(timed)} joined by '+'")
    if len(set(names)) != len(names):
        raise TesseraError("--configs", f"technique repeated in {item!r}")
    for name in names:
        missing = [needed for needed in registry.get(name).requires if needed not in names]
        if missing:
            raise TesseraError("--configs", f"{name!r} in {item!r} needs {', '.join(missing)} in the same configuration")
    return config_of(names)
