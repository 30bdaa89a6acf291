"""Per-pass frame timing that tells the truth on both hardware GPUs and software rasterizers.

Two timers share one interface (`begin_frame()`, `section(name)`, `end_frame()`, `collect()`,
`drain()`, `release()`, and a `method` string recorded with every benchmark result):

* `GpuTimerRing` ("gpu-timer", hardware): each section is bracketed by a GL_TIME_ELAPSED query
  and a GL_PRIMITIVES_GENERATED query. The queries of a frame are read some frames later, only
  once GL_QUERY_RESULT_AVAILABLE says so, so reading them never stalls the pipeline. A fence per
  frame caps the frames in flight (as a swap chain would), so that headless wall-clock frame
  times measure throughput rather than how fast Python can queue commands.
* `CpuFinishTimer` ("cpu-finish", software rasterizers such as llvmpipe): a section is timed with
  the CPU clock and ends with glFinish. On llvmpipe, timer queries only cover the rasterizer
  threads; vertex, tessellation and geometry work runs in the calling thread before the query
  sees anything, so GL_TIME_ELAPSED would under-report exactly the techniques we measure.

moderngl's `Query(time=True, primitives=True)` would be the obvious building block, but it has
no way to ask whether a result is available: reading `.elapsed` blocks. The queries here are
therefore plain GL query objects through PyOpenGL (`GLContext.GL`) on the same context.

Every frame also records `wait_ms`: the time the calling thread spent blocked on the GPU
(glFinish, fence waits). Frame wall time minus that wait is the host (Python + driver) time
per frame that issue 7 asks for.
"""

from __future__ import annotations

import ctypes
import time
from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass, field

TIMING_METHODS = ("cpu-finish", "gpu-timer")

_GL_TIME_ELAPSED = 0x88BF
_GL_PRIMITIVES_GENERATED = 0x8C87
_GL_QUERY_RESULT = 0x8866
_GL_QUERY_RESULT_AVAILABLE = 0x8867
_GL_SYNC_GPU_COMMANDS_COMPLETE = 0x9117
_GL_SYNC_FLUSH_COMMANDS_BIT = 0x00000001
_GL_TIMEOUT_EXPIRED = 0x911B
_FENCE_WAIT_STEP_NS = 100_000_000  # re-check every 0.1 s; a lost GPU must not hang forever
_FENCE_WAIT_LIMIT_S = 30.0


@dataclass
class FrameRecord:
    """What a timer knows about one frame once its GPU results are in."""

    index: int
    passes_ms: dict[str, float] = field(default_factory=dict)
    primitives: dict[str, int] = field(default_factory=dict)
    wait_ms: float = 0.0  # calling thread blocked on the GPU during this frame


class _QueryPool:
    """GL query names, reused so a long benchmark does not create and delete them per frame."""

    def __init__(self, GL):
        self.GL = GL
        self.free: list[int] = []
        self.all: list[int] = []

    def acquire(self) -> int:
        if not self.free:
            names = self.GL.glGenQueries(16)
            fresh = [int(n) for n in names]
            self.all.extend(fresh)
            self.free.extend(fresh)
        return self.free.pop()

    def give_back(self, names) -> None:
        self.free.extend(names)

    def available(self, name: int) -> bool:
        value = ctypes.c_int(0)
        self.GL.glGetQueryObjectiv(name, _GL_QUERY_RESULT_AVAILABLE, ctypes.byref(value))
        return bool(value.value)

    def result(self, name: int) -> int:
        value = ctypes.c_uint64(0)
        self.GL.glGetQueryObjectui64v(name, _GL_QUERY_RESULT, ctypes.byref(value))
        return int(value.value)

    def release(self) -> None:
        if self.all:
            self.GL.glDeleteQueries(len(self.all), (ctypes.c_uint * len(self.all))(*self.all))
        self.all.clear()
        self.free.clear()


class _TimerBase:
    method = ""

    def __init__(self, glcontext, *, count_primitives: bool = True, clock=time.perf_counter):
        self.glcontext = glcontext
        self.GL = glcontext.GL
        self.clock = clock
        self.count_primitives = count_primitives
        self.pool = _QueryPool(self.GL)
        self.next_index = 0  # index the next begin_frame() gets
        self._frame: FrameRecord | None = None
        self._open_section: str | None = None
        self._done: list[FrameRecord] = []

    def begin_frame(self) -> None:
        assert self._frame is None, "begin_frame() twice without end_frame()"
        self._frame = FrameRecord(self.next_index)
        self.next_index += 1

    def collect(self) -> list[FrameRecord]:
        """Frames whose results arrived since the last call, oldest first."""
        done, self._done = self._done, []
        return done

    def _begin_section(self, name: str) -> None:
        assert self._frame is not None, f"section({name!r}) outside begin_frame()/end_frame()"
        assert self._open_section is None, f"section({name!r}) inside section({self._open_section!r})"
        self._open_section = name

    def _finish(self) -> float:
        """glFinish, returning the milliseconds the calling thread waited."""
        start = self.clock()
        self.glcontext.ctx.finish()
        waited = (self.clock() - start) * 1000.0
        if self._frame is not None:
            self._frame.wait_ms += waited
        return waited

    def barrier(self) -> None:
        """A pass is about to read what queued GPU work writes (a texture rendered a moment ago).
        GPU drivers order that themselves; a software rasterizer would block inside the reading
        call, where the time looked like Python's (`host`): CpuFinishTimer waits here instead
        and counts the wait as the GPU's."""

    def release(self) -> None:
        self.pool.release()


class CpuFinishTimer(_TimerBase):
    """CPU clock around glFinish per section: the honest method on a software rasterizer."""

    method = "cpu-finish"

    def __init__(self, glcontext, **kwargs):
        super().__init__(glcontext, **kwargs)
        self._prim_queries: dict[str, int] = {}

    def barrier(self) -> None:
        self._finish()

    @contextmanager
    def section(self, name: str):
        self._begin_section(name)
        self._finish()  # work queued before the section must not be billed to it
        start = self.clock()
        query = self.pool.acquire() if self.count_primitives else None
        if query is not None:
            self.GL.glBeginQuery(_GL_PRIMITIVES_GENERATED, query)
        try:
            yield
        finally:
            if query is not None:
                self.GL.glEndQuery(_GL_PRIMITIVES_GENERATED)
                self._prim_queries[name] = query
            self._finish()
            frame = self._frame
            frame.passes_ms[name] = frame.passes_ms.get(name, 0.0) + (self.clock() - start) * 1000.0
            self._open_section = None

    def end_frame(self) -> None:
        assert self._frame is not None, "end_frame() without begin_frame()"
        self._finish()
        frame = self._frame
        for name, query in self._prim_queries.items():  # finished: reading cannot stall
            frame.primitives[name] = frame.primitives.get(name, 0) + self.pool.result(query)
        self.pool.give_back(self._prim_queries.values())
        self._prim_queries = {}
        self._done.append(frame)
        self._frame = None

    def drain(self) -> list[FrameRecord]:
        return self.collect()


@dataclass
class _PendingFrame:
    record: FrameRecord
    queries: list[tuple[str, str, int]]  # (section, "time" | "primitives", query name)
    fence: object = None
    fence_waited: bool = False


class GpuTimerRing(_TimerBase):
    """Timer and primitive queries per section, read frames later without stalling."""

    method = "gpu-timer"

    def __init__(self, glcontext, *, frames_in_flight: int = 2, depth: int = 6, **kwargs):
        super().__init__(glcontext, **kwargs)
        assert 1 <= frames_in_flight < depth
        self.frames_in_flight = frames_in_flight
        self.depth = depth
        self.pending: deque[_PendingFrame] = deque()
        self._current: _PendingFrame | None = None
        self.stalls = 0  # results read before the GPU said they were ready (ring overflow)

    def begin_frame(self) -> None:
        super().begin_frame()
        self._current = _PendingFrame(self._frame, [])

    @contextmanager
    def section(self, name: str):
        self._begin_section(name)
        time_query = self.pool.acquire()
        self.GL.glBeginQuery(_GL_TIME_ELAPSED, time_query)
        prim_query = self.pool.acquire() if self.count_primitives else None
        if prim_query is not None:
            self.GL.glBeginQuery(_GL_PRIMITIVES_GENERATED, prim_query)
        try:
            yield
        finally:
            if prim_query is not None:
                self.GL.glEndQuery(_GL_PRIMITIVES_GENERATED)
                self._current.queries.append((name, "primitives", prim_query))
            self.GL.glEndQuery(_GL_TIME_ELAPSED)
            self._current.queries.append((name, "time", time_query))
            self._open_section = None

    def end_frame(self) -> None:
        assert self._frame is not None, "end_frame() without begin_frame()"
        current = self._current
        current.fence = self.GL.glFenceSync(_GL_SYNC_GPU_COMMANDS_COMPLETE, 0)
        self.pending.append(current)
        self._limit_frames_in_flight()
        self._harvest(block=False)
        while len(self.pending) > self.depth:  # cannot happen while fences cap the frames in flight
            self.stalls += 1
            self._read(self.pending.popleft())
        self._frame = None
        self._current = None

    def _limit_frames_in_flight(self) -> None:
        unwaited = [p for p in self.pending if not p.fence_waited]
        for frame in unwaited[: max(0, len(unwaited) - self.frames_in_flight)]:
            start = self.clock()
            self._wait_fence(frame.fence)
            frame.fence_waited = True
            self._frame.wait_ms += (self.clock() - start) * 1000.0

    def _wait_fence(self, fence) -> None:
        deadline = self.clock() + _FENCE_WAIT_LIMIT_S
        while (self.GL.glClientWaitSync(fence, _GL_SYNC_FLUSH_COMMANDS_BIT, _FENCE_WAIT_STEP_NS) == _GL_TIMEOUT_EXPIRED
               and self.clock() < deadline):
            pass

    def _harvest(self, block: bool) -> None:
        while self.pending and (block or self._ready(self.pending[0])):
            self._read(self.pending.popleft())

    def _ready(self, frame: _PendingFrame) -> bool:
        return all(self.pool.available(query) for _, _, query in frame.queries)

    def _read(self, frame: _PendingFrame) -> None:
        record = frame.record
        for section, kind, query in frame.queries:
            value = self.pool.result(query)
            if kind == "time":
                record.passes_ms[section] = record.passes_ms.get(section, 0.0) + value / 1e6
            else:
                record.primitives[section] = record.primitives.get(section, 0) + value
        self.pool.give_back(q for _, _, q in frame.queries)
        if frame.fence is not None:
            self.GL.glDeleteSync(frame.fence)
            frame.fence = None
        self._done.append(record)

    def drain(self) -> list[FrameRecord]:
        """Wait for the GPU and return every outstanding frame (for the end of a run)."""
        self.glcontext.ctx.finish()
        self._harvest(block=True)
        return self.collect()

    def release(self) -> None:
        for frame in self.pending:
            if frame.fence is not None:
                self.GL.glDeleteSync(frame.fence)
        self.pending.clear()
        super().release()


def choose_timer(glcontext, method: str = "auto", **kwargs):
    """The honest timer for this renderer: CPU+finish on software rasterizers, GPU queries otherwise."""
    if method == "auto":
        method = "cpu-finish" if glcontext.caps.software else "gpu-timer"
    assert method in TIMING_METHODS, method
    cls = CpuFinishTimer if method == "cpu-finish" else GpuTimerRing
    return cls(glcontext, **kwargs)
