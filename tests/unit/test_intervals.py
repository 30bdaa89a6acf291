"""Confidence intervals across rounds (tessera.bench.intervals), without GL: exact tables checked
by enumeration, levels checked by hand, and coverage checked by simulation on known, seeded
distributions (the skewed shapes frame times have)."""

import itertools
import math
import random

import pytest

from tessera.bench import intervals


def test_binomial_half_cdf_by_hand():
    assert intervals.binomial_cdf_half(0, 5) == 1 / 32
    assert intervals.binomial_cdf_half(1, 5) == 6 / 32
    assert intervals.binomial_cdf_half(5, 5) == 1.0
    assert intervals.binomial_cdf_half(-1, 5) == 0.0


@pytest.mark.parametrize("n, m", [(1, 1), (2, 2), (3, 4), (5, 5), (4, 6)])
def test_mann_whitney_counts_match_enumeration(n, m):
    """counts[u]: arrangements of n a's and m b's with u (a, b) pairs where the b comes first."""
    expected = [0] * (n * m + 1)
    for a_positions in itertools.combinations(range(n + m), n):
        u = sum(1 for a in a_positions for b in set(range(n + m)) - set(a_positions) if b < a)
        expected[u] += 1
    assert list(intervals.mann_whitney_counts(n, m)) == expected
    assert sum(expected) == math.comb(n + m, n)


def test_mann_whitney_tail_for_five_rounds_each():
    # 252 arrangements; U = 0, 1, 2 in 1, 1, 2 of them: P(U <= 2) = 4/252, the 95 % bound's tail.
    assert intervals.mann_whitney_cdf(2, 5, 5) == pytest.approx(4 / 252)
    assert intervals.mann_whitney_cdf(3, 5, 5) == pytest.approx(7 / 252)


def test_normal_approximation_takes_over_close_to_the_exact_tail():
    n = m = 60  # 3600 pairs: beyond the exact table's limit
    assert n * m > intervals.EXACT_PAIRS_LIMIT
    exact = sum(intervals.mann_whitney_counts(n, m)[:1400]) / math.comb(n + m, n)
    assert intervals.mann_whitney_cdf(1399, n, m) == pytest.approx(exact, rel=0.05)


@pytest.mark.parametrize("rounds, ranks, level", [
    (2, (1, 2), 0.5), (3, (1, 3), 0.75), (5, (1, 5), 0.9375),  # too few for 95 %: min..max, its own level
    (6, (1, 6), 1 - 2 / 64), (8, (1, 8), 1 - 2 / 256), (9, (2, 8), 1 - 2 * 10 / 512), (20, (6, 15), None),
])
def test_median_interval_ranks_and_levels(rounds, ranks, level):
    values = [float(v) for v in range(1, rounds + 1)]
    random.Random(rounds).shuffle(values)  # order of the rounds must not matter
    interval = intervals.median_interval(values)
    assert (interval.low, interval.high) == (float(ranks[0]), float(ranks[1]))
    expected = level if level is not None else 1 - 2 * intervals.binomial_cdf_half(ranks[0] - 1, rounds)
    assert interval.level == pytest.approx(expected) and interval.method == "order-statistics"
    assert interval.level >= 0.95 or rounds < 6


def test_one_round_has_no_interval_and_no_cv():
    assert intervals.median_interval([12.0]) is None
    assert intervals.coefficient_of_variation([12.0]) is None


def test_cv_and_median_by_hand():
    assert intervals.coefficient_of_variation([9.0, 10.0, 11.0]) == pytest.approx(0.1)
    assert intervals.median([3.0, 1.0, 2.0]) == 2.0 and intervals.median([4.0, 1.0, 2.0, 3.0]) == 2.5


@pytest.mark.parametrize("draw", [
    lambda rng: rng.lognormvariate(math.log(10.0), 0.3),   # true median 10
    lambda rng: 10.0 + rng.expovariate(1.0) - math.log(2),  # true median 10, long right tail
])
def test_median_interval_covers_the_true_median_as_often_as_it_says(draw):
    rng = random.Random(1234)
    trials, rounds = 3000, 9
    hits = sum(1 for _ in range(trials) if _contains(intervals.median_interval([draw(rng) for _ in range(rounds)]), 10.0))
    level = intervals.median_interval(list(range(rounds))).level  # 96.1 %
    margin = 3 * math.sqrt(level * (1 - level) / trials)
    assert abs(hits / trials - level) < margin


def _contains(interval, value) -> bool:
    return interval.low <= value <= interval.high


def test_ratio_of_identical_runs_is_one_and_not_significant():
    a = [10.0, 10.4, 9.8, 10.1, 10.3]
    estimate = intervals.ratio_of_runs(a, list(a))
    assert estimate.ratio == pytest.approx(1.0) and not estimate.significant
    assert estimate.interval.low < 1.0 < estimate.interval.high
    assert estimate.interval.level == pytest.approx(1 - 2 * 4 / 252)  # d_(3)..d_(23) of 25


def test_a_clean_factor_is_estimated_exactly_and_significant():
    a = [10.0, 10.4, 9.8, 10.1, 10.3]
    estimate = intervals.ratio_of_runs(a, [1.2 * x for x in a])
    assert estimate.ratio == pytest.approx(1.2)  # the pairwise log differences are symmetric about log 1.2
    assert estimate.significant and estimate.interval.low > 1.0


def test_too_few_rounds_can_never_be_significant():
    estimate = intervals.ratio_of_runs([10.0, 10.1, 10.2], [20.0, 20.1, 20.2])
    assert estimate.ratio == pytest.approx(2.0, rel=0.02)
    assert estimate.interval is None and not estimate.significant
    assert intervals.min_rounds_for(0.95) == 4
    assert intervals.ratio_of_runs([1.0, 1.1, 1.2, 1.3], [2.0, 2.1, 2.2, 2.3]).significant


def test_ratio_interval_coverage_and_false_alarms_on_skewed_rounds():
    """5 rounds each, lognormal round medians: the interval holds the true factor >= 96.8 % of the
    time, and two runs of the same thing are called different <= 3.2 % of the time."""
    rng = random.Random(99)
    trials = 2000

    def run(factor):
        return [factor * rng.lognormvariate(math.log(20.0), 0.05) for _ in range(5)]

    covered = sum(1 for _ in range(trials) if _contains(intervals.ratio_of_runs(run(1.0), run(1.1)).interval, 1.1))
    false_alarms = sum(1 for _ in range(trials) if intervals.ratio_of_runs(run(1.0), run(1.0)).significant)
    level = 1 - 2 * 4 / 252
    margin = 3 * math.sqrt(level * (1 - level) / trials)
    assert covered / trials > level - margin
    assert false_alarms / trials < (1 - level) + margin
    # Power: a 10 % change under 5 % round-to-round noise (2 sigma) is found about 2 times in 3 with
    # 5 rounds each (measured 65 % with this seed); a 20 % change (4 sigma) nearly always.
    assert sum(1 for _ in range(200) if intervals.ratio_of_runs(run(1.0), run(1.1)).significant) > 100
    assert sum(1 for _ in range(200) if intervals.ratio_of_runs(run(1.0), run(1.2)).significant) > 190
