"""The benchmark result document, "tessera.bench/1": building, validating, reading, CSV.

Other tools rely on these fields (docs/benchmark.md documents each). A reader must refuse what
it does not understand with one line, never a traceback, so `validate_bench_json` checks every
field the report uses, their types, and that the numbers are finite and ordered.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path

from tessera.errors import TesseraError
from tessera.gl.timing import TIMING_METHODS  # plain strings; importing it loads no GL

SCHEMA = "tessera.bench/1"
SCHEMA_FAMILY = "tessera.bench/"
PASS_NAMES = ("shadow", "main", "overlay")
FRAME_MS_KEYS = ("mean", "std", "min", "max", "p50", "p95", "p99")

_NUMBER = (int, float)

DEVICE_FIELDS = {"vendor": str, "renderer": str, "gl_version": str, "software": bool, "cpu": str,
                 "os": str, "python": str, "packages": dict}
SETTINGS_FIELDS = {"size": list, "duration_s": (*_NUMBER, type(None)), "frames": (int, type(None)),
                   "warmup_s": _NUMBER, "vsync": bool, "lod": str, "msaa": int, "timing": str,
                   "window": bool, "orbit": str}
RESULT_FIELDS = {"config": str, "techniques": list, "frames": int, "duration_s": _NUMBER, "fps": _NUMBER,
                 "low1_fps": _NUMBER, "frame_ms": dict, "passes_ms": dict, "primitives": int,
                 "timing": str, "relative_cost": (*_NUMBER, type(None)), "host_ms": _NUMBER,
                 "gl_debug": dict}
GL_DEBUG_FIELDS = {"errors": int, "warnings": int}


def build_document(*, tessera_version: str, created: str, device: dict, settings: dict,
                   results: list[dict], gl_debug: dict) -> dict:
    return {"schema": SCHEMA, "tessera_version": tessera_version, "created": created, "device": device,
            "settings": settings, "results": results, "gl_debug": gl_debug}


class _Invalid(Exception):
    pass


def validate_bench_json(obj, source: str | os.PathLike = "results") -> dict:
    """Return `obj` if it is a tessera.bench/1 document, else raise TesseraError(source, why)."""
    try:
        _check_document(obj)
    except _Invalid as why:
        raise TesseraError(source, f"not a valid {SCHEMA} result: {why}") from None
    return obj


def _check_document(obj) -> None:
    if not isinstance(obj, dict):
        raise _Invalid(f"expected a JSON object, found {type(obj).__name__}")
    schema = obj.get("schema")
    if not isinstance(schema, str):
        raise _Invalid('no "schema" field; is this a tessera benchmark result?')
    if schema != SCHEMA:
        if schema.startswith(SCHEMA_FAMILY):
            raise _Invalid(f"schema {schema!r} is not the one this tessera reads ({SCHEMA!r})")
        raise _Invalid(f"schema {schema!r} is not a tessera benchmark result")
    _check_fields(obj, {"tessera_version": str, "device": dict, "settings": dict, "results": list,
                        "gl_debug": dict}, "")
    _check_fields(obj["device"], DEVICE_FIELDS, "device.")
    _check_fields(obj["gl_debug"], GL_DEBUG_FIELDS, "gl_debug.")
    _check_settings(obj["settings"])
    if not obj["results"]:
        raise _Invalid("results is empty")
    names = set()
    for i, result in enumerate(obj["results"]):
        _check_result(result, f"results[{i}].")
        if result["config"] in names:
            raise _Invalid(f"results[{i}].config {result['config']!r} appears twice")
        names.add(result["config"])


def _check_settings(settings: dict) -> None:
    _check_fields(settings, SETTINGS_FIELDS, "settings.")
    size = settings["size"]
    if len(size) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in size):
        raise _Invalid(f"settings.size must be [width, height] in pixels, found {size!r}")
    if settings["timing"] not in TIMING_METHODS:
        raise _Invalid(f"settings.timing {settings['timing']!r} is not one of {', '.join(TIMING_METHODS)}")


def _check_result(result, where: str) -> None:
    if not isinstance(result, dict):
        raise _Invalid(f"{where[:-1]} must be an object")
    _check_fields(result, RESULT_FIELDS, where)
    if not all(isinstance(t, str) for t in result["techniques"]):
        raise _Invalid(f"{where}techniques must be a list of names")
    if result["timing"] not in TIMING_METHODS:
        raise _Invalid(f"{where}timing {result['timing']!r} is not one of {', '.join(TIMING_METHODS)}")
    if result["frames"] < 1:
        raise _Invalid(f"{where}frames must be at least 1")
    for key in ("duration_s", "fps", "low1_fps"):
        if result[key] <= 0:
            raise _Invalid(f"{where}{key} must be positive")
    _check_fields(result["frame_ms"], {k: _NUMBER for k in FRAME_MS_KEYS}, f"{where}frame_ms.")
    _check_fields(result["passes_ms"], {k: _NUMBER for k in PASS_NAMES}, f"{where}passes_ms.")
    _check_fields(result["gl_debug"], GL_DEBUG_FIELDS, f"{where}gl_debug.")
    frame = result["frame_ms"]
    ordered = [frame[k] for k in ("min", "p50", "p95", "p99", "max")]
    if any(later < earlier for earlier, later in zip(ordered, ordered[1:])) or frame["min"] < 0:
        raise _Invalid(f"{where}frame_ms must satisfy 0 <= min <= p50 <= p95 <= p99 <= max")


def _check_fields(obj: dict, fields: dict, where: str) -> None:
    for key, kind in fields.items():
        if key not in obj:
            raise _Invalid(f"{where}{key} is missing")
        value = obj[key]
        # bool is an int in Python; a JSON true must not pass as a count, nor 1 as a flag.
        if (isinstance(value, bool) and kind is not bool and bool not in _as_tuple(kind)) \
                or not isinstance(value, kind):
            raise _Invalid(f"{where}{key} has the wrong type ({type(value).__name__})")
        if isinstance(value, float) and not math.isfinite(value):
            raise _Invalid(f"{where}{key} is not a finite number")


def _as_tuple(kind) -> tuple:
    return kind if isinstance(kind, tuple) else (kind,)


def dumps(document: dict) -> str:
    """JSON text; NaN/inf are bugs here (a reader could not parse them), so they raise."""
    return json.dumps(document, indent=2, allow_nan=False) + "\n"


def load_bench_json(path: str | os.PathLike) -> dict:
    return validate_bench_json(read_json(path), Path(path))


def read_json(path: str | os.PathLike):
    """A result file's JSON, or a one-line TesseraError saying why it cannot be read."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TesseraError(path, "no such file") from None
    except IsADirectoryError:
        raise TesseraError(path, "is a folder, not a result file") from None
    except UnicodeDecodeError:
        raise TesseraError(path, "not a text file (expected tessera benchmark JSON)") from None
    except OSError as exc:
        raise TesseraError(path, f"cannot read: {exc.strerror}") from None
    try:
        obj = json.loads(text, parse_constant=_refuse_constant)
    except (ValueError, RecursionError) as exc:
        where = f" at line {exc.lineno} column {exc.colno}" if isinstance(exc, json.JSONDecodeError) else ""
        raise TesseraError(path, f"not valid JSON{where}") from None
    return obj


def _refuse_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


CSV_COLUMNS = ("device", "config", "techniques", "frames", "duration_s", "fps", "low1_fps",
               *(f"frame_ms_{k}" for k in FRAME_MS_KEYS), *(f"{p}_ms" for p in PASS_NAMES),
               "primitives", "host_ms", "relative_cost", "timing", "gl_errors", "gl_warnings")


def to_csv(document: dict) -> str:
    """One row per configuration, the same numbers as the JSON (spreadsheet-friendly)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    device = document["device"]["renderer"]
    for r in document["results"]:
        writer.writerow([device, r["config"], " ".join(r["techniques"]), r["frames"], _num(r["duration_s"]),
                         _num(r["fps"]), _num(r["low1_fps"]), *(_num(r["frame_ms"][k]) for k in FRAME_MS_KEYS),
                         *(_num(r["passes_ms"][p]) for p in PASS_NAMES), r["primitives"], _num(r["host_ms"]),
                         "" if r["relative_cost"] is None else _num(r["relative_cost"]), r["timing"],
                         r["gl_debug"]["errors"], r["gl_debug"]["warnings"]])
    return out.getvalue()


def _num(value: float) -> str:
    return f"{value:.6g}"
