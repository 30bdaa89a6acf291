"""The measuring loop: per configuration a warm-up, then a measured run, then statistics.

Rounds (`repeat`): the whole configuration list is measured `repeat` times, and each round
starts one configuration later in the list (round r runs configs[r:] + configs[:r]), so a drift
of the machine over the run (a background job, thermal throttling) is spread over every
configuration instead of landing on whichever runs last; with as many rounds as configurations
each one runs once in every position. Every round has its own warm-up, since the switch to a
configuration changes what is cached. A result holds its figures pooled over all rounds' frames,
each round's own figures, and the across-rounds median with its CI (tessera.bench.stability).

The loop knows nothing about GL or the renderer: it is given a `draw(t)` that renders one frame
at orbit time `t` through the timer, a `present()` (a window's swap; nothing headless), a way to
switch configurations, and a clock. That keeps it testable with a fake renderer and keeps the
one place where wall-clock frame times are taken obvious.

Camera orbit: by default `t` is the wall-clock time since the start of the measured run, as in
the thesis (the camera orbits in real time, and every configuration covers the same stretch of
the orbit in its --duration). With `orbit_step_s` the orbit advances a fixed step per frame
instead, so with --frames every configuration renders exactly the same views.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from tessera.bench.matrix import BASE_NAME, Config
from tessera.bench.schema import PASS_NAMES
from tessera.bench.stability import ROUND_STATISTIC, across_rounds
from tessera.bench.stats import add_relative_costs, summarize_run

PROGRESS_INTERVAL_S = 0.1  # progress callbacks at most this often: they must not cost frame time


@dataclass(frozen=True)
class BenchPlan:
    configs: Sequence[Config]
    duration_s: float | None = 10.0  # measured seconds per configuration, or
    frames: int | None = None  # measured frames per configuration (takes precedence)
    warmup_s: float = 1.0  # at least one un-timed frame is always drawn (variant compiles, uploads)
    orbit_step_s: float | None = None  # None: the orbit follows wall time
    repeat: int = 1  # rounds over the whole configuration list

    def __post_init__(self):
        assert self.configs, "no configurations"
        assert self.repeat >= 1
        assert self.frames is not None or (self.duration_s is not None and self.duration_s > 0)
        assert self.frames is None or self.frames >= 1
        assert self.warmup_s >= 0

    @property
    def orbit(self) -> str:
        return "wall-clock" if self.orbit_step_s is None else f"fixed-step:{self.orbit_step_s:g}s"

    def round_order(self, round_index: int) -> list[Config]:
        """Round r starts at configuration r (mod the count): each position is shared out evenly."""
        shift = round_index % len(self.configs)
        return [*self.configs[shift:], *self.configs[:shift]]

    @property
    def steps(self) -> int:
        """Measured (round, configuration) runs in the whole benchmark."""
        return self.repeat * len(self.configs)


@dataclass
class RoundRun:
    """The raw measurements of one configuration in one round."""

    round: int
    position: int  # where in the round's order it ran
    frame_ms: list[float]
    seconds: float
    passes: list[dict]
    primitives: list[dict]
    host_ms: list[float]
    gl_debug: dict


@dataclass
class Hooks:
    """What the loop calls; the command wires these to the renderer, target and timer."""

    apply_config: Callable[[Config], None]
    draw: Callable[[float], None]  # one frame at orbit time t, bracketed by the timer
    present: Callable[[], None] = lambda: None
    debug_counts: Callable[[], dict] = lambda: {"errors": 0, "warnings": 0}
    progress: Callable[[int, Config, str, float], None] | None = None  # (step, config, phase, 0..1)


class Runner:
    def __init__(self, plan: BenchPlan, hooks: Hooks, timer, clock=time.perf_counter):
        self.plan = plan
        self.hooks = hooks
        self.timer = timer
        self.clock = clock
        self._last_progress = float("-inf")

    def run(self) -> list[dict]:
        """Every round; interrupted (Ctrl-C, `timeout --signal=INT`) after at least one complete
        round, the complete rounds are the results (`interrupted` says so) and the partial one is
        dropped, so every configuration keeps the same number of rounds."""
        runs: dict[str, list[RoundRun]] = {config.name: [] for config in self.plan.configs}
        self.interrupted = False
        step = 0
        try:
            for round_index in range(self.plan.repeat):
                this_round = []
                for position, config in enumerate(self.plan.round_order(round_index)):
                    this_round.append((config.name, self._run_config(step, config, round_index, position)))
                    step += 1
                for name, run in this_round:
                    runs[name].append(run)
        except KeyboardInterrupt:
            if not runs[self.plan.configs[0].name]:
                raise
            self.interrupted = True
        results = [self._result(config, runs[config.name]) for config in self.plan.configs]
        add_relative_costs(results, BASE_NAME)
        return results

    def _run_config(self, step: int, config: Config, round_index: int, position: int) -> RoundRun:
        before = dict(self.hooks.debug_counts())  # a switch that warns is billed to its configuration
        self.hooks.apply_config(config)
        self._warm_up(step, config)
        frame_ms, present_ms, first, seconds, records = self._measure(step, config)
        records.update((r.index, r) for r in self.timer.drain())  # results still in flight
        frames = [records[first + i] for i in range(len(frame_ms))]
        host_ms = [max(0.0, total - rec.wait_ms - present) for total, rec, present in zip(frame_ms, frames, present_ms)]
        after = self.hooks.debug_counts()
        return RoundRun(round_index, position, frame_ms, seconds, [r.passes_ms for r in frames],
                        [r.primitives for r in frames], host_ms,
                        {k: int(after[k]) - int(before[k]) for k in ("errors", "warnings")})

    def _result(self, config: Config, runs: list[RoundRun]) -> dict:
        """Pooled figures over every round's frames, each round's own, and the across-rounds CI."""
        def pooled(field: str) -> list:
            return [item for run in runs for item in getattr(run, field)]

        result = {"config": config.name, "techniques": config.ordered_techniques}
        result.update(summarize_run(pooled("frame_ms"), sum(run.seconds for run in runs), pooled("passes"),
                                    pooled("primitives"), pooled("host_ms"), PASS_NAMES))
        result["timing"] = self.timer.method
        result["gl_debug"] = {k: sum(run.gl_debug[k] for run in runs) for k in ("errors", "warnings")}
        result["rounds"] = [self._round_summary(run) for run in runs]
        result["across_rounds"] = across_rounds([r["frame_ms"][ROUND_STATISTIC] for r in result["rounds"]])
        return result

    @staticmethod
    def _round_summary(run: RoundRun) -> dict:
        summary = summarize_run(run.frame_ms, run.seconds, run.passes, run.primitives, run.host_ms, PASS_NAMES)
        del summary["primitives_by_pass"]  # the pooled result has it; per round it only repeats
        return {"round": run.round, "position": run.position, **summary, "gl_debug": run.gl_debug}

    def _orbit_time(self, frame: int, elapsed_s: float) -> float:
        step = self.plan.orbit_step_s
        return elapsed_s if step is None else frame * step

    def _frame(self, t: float) -> float:
        """Draw one frame and present it; return the milliseconds present() took (a swap can block)."""
        self.hooks.draw(t)
        start = self.clock()
        self.hooks.present()
        return (self.clock() - start) * 1000.0

    def _warm_up(self, index: int, config: Config) -> None:
        start = self.clock()
        frame = 0
        while frame == 0 or self.clock() - start < self.plan.warmup_s:
            self._frame(self._orbit_time(frame, self.clock() - start))
            frame += 1
            self._report(index, config, "warm-up", (self.clock() - start) / max(self.plan.warmup_s, 1e-9))
        self.timer.drain()  # warm-up frames are not results

    def _measure(self, index: int, config: Config):
        plan = self.plan
        records = {}
        first = self.timer.next_index
        frame_ms: list[float] = []
        present_ms: list[float] = []
        start = previous = self.clock()
        while not self._done(len(frame_ms), previous - start):
            present_ms.append(self._frame(self._orbit_time(len(frame_ms), previous - start)))
            now = self.clock()
            frame_ms.append((now - previous) * 1000.0)
            previous = now
            records.update((r.index, r) for r in self.timer.collect())
            done = len(frame_ms) / plan.frames if plan.frames else (now - start) / plan.duration_s
            self._report(index, config, "measure", done)
        return frame_ms, present_ms, first, previous - start, records

    def _done(self, frames: int, elapsed_s: float) -> bool:
        if self.plan.frames is not None:
            return frames >= self.plan.frames
        return elapsed_s >= self.plan.duration_s

    def _report(self, index: int, config: Config, phase: str, fraction: float) -> None:
        if self.hooks.progress is None:
            return
        now = self.clock()
        if now - self._last_progress >= PROGRESS_INTERVAL_S or fraction >= 1.0:
            self._last_progress = now
            self.hooks.progress(index, config, phase, min(1.0, fraction))


def run_benchmark(plan: BenchPlan, hooks: Hooks, timer, clock=time.perf_counter) -> list[dict]:
    """The results; fewer rounds than planned (len(result["rounds"])) when interrupted."""
    return Runner(plan, hooks, timer, clock).run()
