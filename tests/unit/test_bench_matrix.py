"""The benchmark configuration matrix: names, the 16 subsets, the thesis' regimes, refusals."""

import pytest

from tessera.passes.registry import thesis_techniques
from tessera.bench.matrix import all_configs, config_of, parse_configs, seed_configs
from tessera.errors import TesseraError


def test_all_is_the_sixteen_distinct_subsets_starting_with_base():
    configs = all_configs()
    assert len(configs) == 16
    assert len({c.techniques for c in configs}) == 16
    assert configs[0].name == "base" and configs[0].techniques == frozenset()
    assert configs[-1].name == "+".join(thesis_techniques())
    assert all("text" not in c.techniques for c in configs)
    assert [len(c.techniques) for c in configs] == sorted(len(c.techniques) for c in configs)


def test_seed_is_the_thesis_four_regimes():
    names = [c.name for c in seed_configs()]
    assert names == ["base", "lighting+shadows+normalmap", "displacement+lighting+normalmap",
                     "displacement+lighting+shadows+normalmap"]
    assert parse_configs("seed") == seed_configs()
    assert parse_configs(" all ") == all_configs()


def test_names_are_canonical_whatever_the_order_typed():
    assert parse_configs("shadows+lighting, base ,displacement+lighting") == [
        config_of(["lighting", "shadows"]), config_of([]), config_of(["displacement", "lighting"])]
    assert parse_configs("lighting+shadows,shadows+lighting") == [config_of(["lighting", "shadows"])]
    assert config_of(["normalmap", "displacement"]).ordered_techniques == ["displacement", "normalmap"]


@pytest.mark.parametrize("text, words", [
    ("lighting+bloom", "unknown technique 'bloom'"),
    ("lighting,,shadows", "empty configuration"),
    ("lighting,", "empty configuration"),
    ("lighting+lighting", "repeated"),
    ("text", "always off"),
    ("", "empty configuration"),
])
def test_bad_lists_are_refused_in_one_line(text, words):
    with pytest.raises(TesseraError) as caught:
        parse_configs(text)
    message = caught.value.one_line()
    assert message.startswith("--configs: ") and words in message and "\n" not in message


def test_explicit_lists_may_name_any_registered_technique_but_text():
    from tessera.passes import TECHNIQUES

    extra = [t for t in TECHNIQUES if t not in thesis_techniques() and t != "text"]
    for name in extra:
        (config,) = parse_configs(f"{name}+lighting")
        assert config.name == f"lighting+{name}" and config.techniques == {"lighting", name}
    assert all(set(c.techniques) <= set(thesis_techniques()) for c in all_configs() + seed_configs())
