"""Warnings a repeated run carries, and the across-rounds summary (no GL)."""

import pytest

from tessera.bench import stability

QUIET = {"cpu_count": 2, "cpu_governor": None, "load_average": [0.1, 0.1, 0.1],
         "busy": {"wall_s": 30.0, "cpus": 2, "own_cpu_s": 50.0, "other_cpu_s": 0.6, "other_cpu_share": 0.01,
                  "load_average_start": [0.1, 0.1, 0.1], "load_average_end": [1.9, 0.6, 0.2]}}


def document(round_p50s, device=QUIET):
    return {"device": device, "results": [{"config": "base", "across_rounds": stability.across_rounds(round_p50s)}]}


def test_quiet_consistent_runs_carry_no_warnings():
    assert stability.warnings(document([10.0, 10.1, 9.9, 10.05, 10.0])) == []


def test_scattered_rounds_warn_with_their_cv():
    (line,) = stability.warnings(document([10.0, 12.0, 9.0, 11.0, 10.0]))
    assert line.startswith("base: its 5 rounds scatter by CV 11.0% (> 5%)")  # sd 1.14 / mean 10.4


def test_one_round_has_no_cv_to_warn_about():
    assert stability.warnings(document([10.0])) == []


@pytest.mark.parametrize("change, words", [
    (lambda d: d["busy"].update(other_cpu_share=0.4, other_cpu_s=24.0), "other processes used 40% of the 2 CPUs' time"),
    (lambda d: d["busy"].update(load_average_start=[1.7, 1.0, 0.5]), "1-minute load average 1.7 on 2 CPUs"),
    (lambda d: d.update(cpu_governor="powersave"), "governor is 'powersave'"),
])
def test_a_busy_machine_is_named(change, words):
    device = {**QUIET, "busy": dict(QUIET["busy"])}
    change(device)
    lines = stability.warnings(document([10.0, 10.0, 10.0], device))
    assert len(lines) == 1 and words in lines[0]


def test_the_end_load_average_is_not_held_against_the_run():
    """At the end the load includes the benchmark's own threads; only the start says who else ran."""
    assert QUIET["busy"]["load_average_end"][0] > stability.LOAD_WARN_PER_CPU * 2
    assert stability.busy_warnings(QUIET) == []


def test_across_rounds_summary():
    summary = stability.across_rounds([12.0, 10.0, 11.0, 13.0, 9.0])
    assert summary == {"statistic": "p50", "rounds": 5, "median_ms": 11.0, "ci_low_ms": 9.0, "ci_high_ms": 13.0,
                       "ci_level": 0.9375, "ci_method": "order-statistics", "cv": pytest.approx(0.1437, abs=1e-4)}
