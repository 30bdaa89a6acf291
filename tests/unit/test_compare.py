"""`tessera compare`: verdicts per configuration on results whose rounds are known, one-line
errors on bad files, exit 0 whatever the verdict (no GL)."""

import pytest

from test_bench_schema import sample_document, sample_v1_document
from tessera.bench import compare
from tessera.bench.schema import dumps
from tessera.cli import main

CONFIGS = ("base", "lighting", "displacement+lighting")


def write(tmp_path, name, document):
    path = tmp_path / name
    path.write_text(dumps(document))
    return str(path)


def run_compare(capsys, *args):
    code = main(["compare", *args])
    out, err = capsys.readouterr()
    return code, out, err


def verdict_lines(out):
    return {line.split()[0]: line for line in out.splitlines() if line.split() and line.split()[0] in CONFIGS}


def test_a_run_against_itself_shows_no_significant_difference(tmp_path, capsys):
    path = write(tmp_path, "a.json", sample_document(CONFIGS, rounds=5))
    code, out, err = run_compare(capsys, path, path)
    assert code == 0 and err == ""
    lines = verdict_lines(out)
    assert len(lines) == 3
    for line in lines.values():
        assert "no significant difference (+0.0 %, 95 % CI" in line and "(5 rounds)" in line
    assert "llvmpipe (LLVM 15.0.6, 256 bits)" in out and "timing cpu-finish" in out  # renderer and method said


def test_a_slower_run_is_slower_and_the_reverse_faster(tmp_path, capsys):
    a = write(tmp_path, "a.json", sample_document(CONFIGS, rounds=5))
    b = write(tmp_path, "b.json", sample_document(CONFIGS, rounds=5, p50_scale=1.3))
    code, out, _ = run_compare(capsys, a, b)
    assert code == 0
    assert all("slower by 30.0 % (95 % CI" in line for line in verdict_lines(out).values())
    code, out, _ = run_compare(capsys, b, a)
    assert code == 0
    assert all("faster by 23.1 % (95 % CI" in line for line in verdict_lines(out).values())  # 1 - 1/1.3


def test_the_interval_is_in_the_words():
    a = sample_document(CONFIGS, rounds=5)
    b = sample_document(CONFIGS, rounds=5, p50_scale=1.3)
    (base, *_) = compare.compare_documents(a, b)
    interval = base.estimate.interval
    text = compare.describe(base, "A", "B")
    assert text == (f"slower by 30.0 % (95 % CI {(interval.low - 1) * 100:.1f}–{(interval.high - 1) * 100:.1f} %)")
    assert interval.low > 1.0 and base.verdict == "slower"


def test_overlapping_rounds_are_not_a_difference():
    a = sample_document(CONFIGS, rounds=6)
    b = sample_document(CONFIGS, rounds=6, p50_scale=1.005)  # 0.5 %: inside the rounds' own spread
    assert {c.verdict for c in compare.compare_documents(a, b)} == {"same"}


def test_one_round_files_cannot_be_told_apart_and_say_why(tmp_path, capsys):
    old = write(tmp_path, "old.json", sample_v1_document(CONFIGS))
    new = write(tmp_path, "new.json", sample_document(CONFIGS, rounds=5, p50_scale=2.0))
    code, out, _ = run_compare(capsys, old, new)
    assert code == 0
    for line in verdict_lines(out).values():
        assert "too few rounds to tell (1 and 5; 95 % needs 4 in each" in line
    assert "tessera.bench/1" in out


def test_configurations_in_one_file_only_are_named(tmp_path, capsys):
    a = write(tmp_path, "a.json", sample_document(("base", "lighting"), rounds=5))
    b = write(tmp_path, "b.json", sample_document(("base", "displacement+lighting"), rounds=5))
    _, out, _ = run_compare(capsys, a, b)
    lines = verdict_lines(out)
    assert lines["lighting"].endswith("only in A") and lines["displacement+lighting"].endswith("only in B")


def test_differing_settings_are_listed(tmp_path, capsys):
    other = sample_document(CONFIGS, rounds=5)
    other["settings"]["msaa"] = 4
    other["device"]["renderer"] = "NVIDIA GeForce RTX 3080/PCIe/SSE2"
    a = write(tmp_path, "a.json", sample_document(CONFIGS, rounds=5))
    _, out, _ = run_compare(capsys, a, write(tmp_path, "b.json", other))
    assert "differs: msaa: 0 -> 4" in out
    assert "differs: renderer: llvmpipe (LLVM 15.0.6, 256 bits) -> NVIDIA GeForce RTX 3080/PCIe/SSE2" in out


def test_warnings_of_each_run_are_repeated(tmp_path, capsys):
    noisy = sample_document(CONFIGS, rounds=5)
    noisy["warnings"] = ["machine busy: other processes used 40% of the 2 CPUs' time during the run"]
    a = write(tmp_path, "a.json", noisy)
    _, out, _ = run_compare(capsys, a, a)
    assert out.count("   warning: machine busy: other processes used 40%") == 2


@pytest.mark.parametrize("content, words", [
    (None, "no such file"),
    ("{", "not valid JSON"),
    ('{"schema": "tessera.quality/1"}', "not a tessera benchmark result"),
    ('{"schema": "tessera.bench/9"}', "not one this tessera reads"),
])
def test_bad_files_are_one_line_errors(tmp_path, capsys, content, words):
    good = write(tmp_path, "good.json", sample_document(CONFIGS, rounds=5))
    bad = tmp_path / "bad.json"
    if content is not None:
        bad.write_text(content)
    code, out, err = run_compare(capsys, good, str(bad))
    assert code == 2 and words in err and str(bad) in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("level", ["0.3", "1", "x", "95"])
def test_bad_levels_are_refused(tmp_path, capsys, level):
    good = write(tmp_path, "good.json", sample_document(CONFIGS, rounds=5))
    assert main(["compare", good, good, "--level", level]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tessera: --level: ") and err.count("\n") == 1  # one line, no usage block


def test_a_higher_level_needs_more_rounds(tmp_path, capsys):
    a = write(tmp_path, "a.json", sample_document(CONFIGS, rounds=4))
    b = write(tmp_path, "b.json", sample_document(CONFIGS, rounds=4, p50_scale=1.3))
    _, out95, _ = run_compare(capsys, a, b)
    _, out99, _ = run_compare(capsys, a, b, "--level", "99%")
    assert all("slower by 30.0 %" in line for line in verdict_lines(out95).values())
    assert all("too few rounds to tell (4 and 4; 99 % needs 5 in each" in line for line in verdict_lines(out99).values())
