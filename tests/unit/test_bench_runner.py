"""The measuring loop, driven by a fake renderer on a fake clock (no GL): warm-up, frame counts,
duration, per-pass figures, waits, relative costs and late-arriving timer results."""

from types import SimpleNamespace

import pytest

from tessera.bench.matrix import parse_configs
from tessera.bench.runner import BenchPlan, Hooks, run_benchmark
from tessera.gl.timing import CpuFinishTimer, FrameRecord


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def advance_ms(self, ms: float) -> None:
        self.now += ms / 1000.0


class FakeGLContext:
    """Just enough of GLContext for CpuFinishTimer without primitive queries: finish() takes time."""

    def __init__(self, clock: FakeClock, finish_ms: float):
        self.clock = clock
        self.finish_ms = finish_ms
        self.GL = SimpleNamespace()
        self.ctx = SimpleNamespace(finish=lambda: clock.advance_ms(self.finish_ms))
        self.caps = SimpleNamespace(software=True)


# Milliseconds of Python work per pass, by technique; the GPU part shows up as finish() time.
COST_MS = {"shadows": ("shadow", 3.0), "displacement": ("main", 5.0), "lighting": ("main", 1.0)}


class FakeRenderer:
    def __init__(self, clock: FakeClock, timer):
        self.clock = clock
        self.timer = timer
        self.techniques = frozenset()
        self.times: list[float] = []

    def draw(self, t: float) -> None:
        self.times.append(t)
        self.timer.begin_frame()
        if "shadows" in self.techniques:
            with self.timer.section("shadow"):
                self.clock.advance_ms(COST_MS["shadows"][1])
        with self.timer.section("main"):
            self.clock.advance_ms(2.0 + sum(COST_MS[t][1] for t in self.techniques if COST_MS.get(t, ("",))[0] == "main"))
        self.timer.end_frame()


def run(configs="base,lighting,shadows+displacement", finish_ms=0.0, timer_factory=None, apply=None, **plan):
    clock = FakeClock()
    glcontext = FakeGLContext(clock, finish_ms)
    timer = (timer_factory or (lambda: CpuFinishTimer(glcontext, count_primitives=False, clock=clock)))()
    renderer = FakeRenderer(clock, timer)
    progress = []

    def switch(config):
        renderer.techniques = config.techniques
        renderer.times.clear()

    hooks = Hooks(apply_config=apply or switch, draw=renderer.draw,
                  progress=lambda i, c, phase, f: progress.append((i, c.name, phase, f)))
    results = run_benchmark(BenchPlan(parse_configs(configs), **plan), hooks, timer, clock=clock)
    return results, renderer, progress


def test_frame_count_and_per_pass_times_follow_the_work():
    results, renderer, _ = run(frames=20, warmup_s=0.0)
    base, lighting, heavy = results
    assert [r["frames"] for r in results] == [20, 20, 20]
    assert base["frame_ms"]["mean"] == pytest.approx(2.0)
    assert lighting["passes_ms"] == pytest.approx({"shadow": 0.0, "main": 3.0, "overlay": 0.0})
    assert heavy["passes_ms"] == pytest.approx({"shadow": 3.0, "main": 7.0, "overlay": 0.0})
    assert heavy["fps"] == pytest.approx(100.0)
    assert heavy["relative_cost"] == pytest.approx(5.0)
    assert base["relative_cost"] == 1.0
    assert all(r["timing"] == "cpu-finish" for r in results)
    assert heavy["techniques"] == ["displacement", "shadows"]


def test_waiting_for_the_gpu_is_not_host_time():
    # Each finish() blocks 1 ms; the base frame has a main section (2 finishes) and the frame end (1).
    results, _, _ = run("base", finish_ms=1.0, frames=10, warmup_s=0.0)
    (base,) = results
    assert base["frame_ms"]["mean"] == pytest.approx(5.0)
    assert base["passes_ms"]["main"] == pytest.approx(3.0)  # work + the finish that ends the section
    assert base["host_ms"] == pytest.approx(2.0)
    assert base["host_share"] == pytest.approx(0.4)


def test_duration_mode_runs_until_the_time_is_up_and_the_orbit_follows_wall_time():
    results, renderer, _ = run("base", duration_s=0.1, warmup_s=0.05)
    (base,) = results
    assert base["frames"] == 50  # 2 ms frames for 100 ms
    assert base["duration_s"] == pytest.approx(0.1)
    assert renderer.times[:3] == pytest.approx([0.0, 0.002, 0.004])  # warm-up frames, from t = 0
    assert len(renderer.times) == 25 + 50


def test_fixed_orbit_step_gives_every_configuration_the_same_views():
    results, renderer, _ = run("base,shadows", frames=4, warmup_s=0.0, orbit_step_s=0.5)
    assert renderer.times[-4:] == [0.0, 0.5, 1.0, 1.5]


def test_warm_up_draws_at_least_one_untimed_frame():
    _, renderer, progress = run("base", frames=3, warmup_s=0.0)
    assert len(renderer.times) == 4
    assert ("warm-up" in {p[2] for p in progress}) and progress[-1][2:] == ("measure", 1.0)


class LaggingTimer:
    """Returns each frame's record three frames late, like a GPU timer-query ring."""

    method = "gpu-timer"

    def __init__(self, clock):
        self.clock = clock
        self.next_index = 0
        self.pending: list[FrameRecord] = []
        self.ready: list[FrameRecord] = []

    def begin_frame(self):
        self.pending.append(FrameRecord(self.next_index, {"main": 1.0 + self.next_index}, {"main": 7}, 0.5))
        self.next_index += 1

    def section(self, name):
        from contextlib import nullcontext
        return nullcontext()

    def end_frame(self):
        while len(self.pending) > 3:
            self.ready.append(self.pending.pop(0))

    def collect(self):
        ready, self.ready = self.ready, []
        return ready

    def drain(self):
        self.ready.extend(self.pending)
        self.pending = []
        return self.collect()


def test_late_timer_results_are_matched_to_their_frames():
    clock = FakeClock()
    timer = LaggingTimer(clock)
    renderer = FakeRenderer(clock, timer)
    hooks = Hooks(apply_config=lambda c: None, draw=renderer.draw)
    (result,) = run_benchmark(BenchPlan(parse_configs("base"), frames=10, warmup_s=0.0), hooks, timer, clock=clock)
    # The warm-up frame is index 0; measured frames 1..10 carry main = 2..11 ms -> mean 6.5.
    assert result["passes_ms"]["main"] == pytest.approx(6.5)
    assert result["primitives"] == 7
    assert result["timing"] == "gpu-timer"
    assert result["host_ms"] == pytest.approx(1.5)  # 2 ms frames, 0.5 ms waiting


def test_gl_debug_counts_are_per_configuration():
    clock = FakeClock()
    timer = CpuFinishTimer(FakeGLContext(clock, 0.0), count_primitives=False, clock=clock)
    renderer = FakeRenderer(clock, timer)
    counts = {"errors": 0, "warnings": 0}

    def apply(config):
        renderer.techniques = config.techniques
        if "lighting" in config.techniques:
            counts["warnings"] += 2

    hooks = Hooks(apply_config=apply, draw=renderer.draw, debug_counts=lambda: dict(counts))
    results = run_benchmark(BenchPlan(parse_configs("base,lighting"), frames=2, warmup_s=0.0), hooks, timer, clock=clock)
    # What switching to a configuration causes is billed to that configuration.
    assert [r["gl_debug"] for r in results] == [{"errors": 0, "warnings": 0}, {"errors": 0, "warnings": 2}]


def run_rounds(configs, renderer_class=FakeRenderer, on_switch=None, **plan):
    """The plan on a fresh fake clock and renderer; returns the results and the switches made
    (`on_switch(switches)` runs after each, e.g. to interrupt)."""
    clock = FakeClock()
    timer = CpuFinishTimer(FakeGLContext(clock, 0.0), count_primitives=False, clock=clock)
    renderer = renderer_class(clock, timer)
    switches = []

    def apply(config):
        renderer.techniques = config.techniques
        switches.append(config.name)
        if on_switch:
            on_switch(switches)

    results = run_benchmark(BenchPlan(parse_configs(configs), **plan), Hooks(apply_config=apply, draw=renderer.draw),
                            timer, clock=clock)
    return results, switches


def test_rounds_rotate_the_order_and_each_result_keeps_its_rounds():
    results, order = run_rounds("base,lighting,shadows", frames=5, warmup_s=0.0, repeat=4)
    assert order == ["base", "lighting", "shadows", "lighting", "shadows", "base",
                     "shadows", "base", "lighting", "base", "lighting", "shadows"]
    assert [r["config"] for r in results] == ["base", "lighting", "shadows"]  # results in the list's order
    base, lighting, shadows = results
    assert [r["position"] for r in lighting["rounds"]] == [1, 0, 2, 1]
    assert [r["round"] for r in lighting["rounds"]] == [0, 1, 2, 3]
    assert lighting["frames"] == 20 and all(r["frames"] == 5 for r in lighting["rounds"])
    across = shadows["across_rounds"]
    assert across["rounds"] == 4 and across["median_ms"] == pytest.approx(5.0)  # 2 ms main + 3 ms shadow
    assert across["cv"] == pytest.approx(0.0, abs=1e-9) and across["ci_low_ms"] == pytest.approx(5.0)
    assert across["ci_level"] == pytest.approx(0.875) and across["ci_method"] == "order-statistics"
    assert shadows["relative_cost"] == pytest.approx(2.5)
    assert [r["relative_cost"] for r in shadows["rounds"]] == pytest.approx([2.5] * 4)


class DriftingRenderer(FakeRenderer):
    """Every frame costs more than the one before: a machine that slows down during the run."""

    def draw(self, t):
        super().draw(t)
        self.clock.advance_ms(0.01 * len(self.times))


def test_round_relative_costs_pair_each_config_with_the_base_of_its_own_round():
    (base, lighting), _ = run_rounds("base,lighting", DriftingRenderer, frames=10, warmup_s=0.0, repeat=3)
    for b, r in zip(base["rounds"], lighting["rounds"]):
        assert r["relative_cost"] == pytest.approx(r["frame_ms"]["mean"] / b["frame_ms"]["mean"])
    # the drift makes later rounds slower: the rounds scatter and the CV says so
    assert base["across_rounds"]["cv"] > 0.01
    assert base["across_rounds"]["ci_low_ms"] < base["across_rounds"]["median_ms"] < base["across_rounds"]["ci_high_ms"]


def test_progress_counts_steps_over_all_rounds():
    results, _, progress = run("base,lighting", frames=2, warmup_s=0.0, repeat=3)
    assert {p[0] for p in progress} == set(range(6))
    assert all(len(r["rounds"]) == 3 for r in results)


def test_an_interrupt_keeps_the_complete_rounds_and_drops_the_partial_one():
    def interrupt(switches):
        if len(switches) == 5:  # round 3, its first configuration: Ctrl-C
            raise KeyboardInterrupt

    results, _ = run_rounds("base,lighting", on_switch=interrupt, frames=3, warmup_s=0.0, repeat=4)
    assert [len(r["rounds"]) for r in results] == [2, 2] and results[0]["frames"] == 6
    assert results[0]["across_rounds"]["rounds"] == 2


def test_an_interrupt_before_one_complete_round_is_not_a_result():
    def apply(config):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run("base,lighting", frames=3, warmup_s=0.0, repeat=3, apply=apply)
