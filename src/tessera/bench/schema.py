"""The benchmark result document, "tessera.bench/2": building, validating, reading, CSV.

Other tools rely on these fields (docs/benchmark.md documents each). A reader must refuse what
it does not understand with one line, never a traceback, so `validate_bench_json` checks every
field the report uses, their types, and that the numbers are finite and ordered.

Version 2 adds repeated rounds (`settings.repeat`, each result's `rounds` and `across_rounds`),
how busy the machine was (`device.busy`) and the run's `warnings`. Version 1 files (one round)
are still read: `load_bench_json` validates them as version 1 and then fills the version 2
fields from their single run (`upgrade_v1`), so readers handle one shape.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import math
import os
from pathlib import Path

from tessera.errors import TesseraError
from tessera.gl.timing import TIMING_METHODS  # plain strings; importing it loads no GL

SCHEMA = "tessera.bench/2"
SCHEMA_V1 = "tessera.bench/1"
READABLE_SCHEMAS = (SCHEMA_V1, SCHEMA)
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
_OPTIONAL_NUMBER = (*_NUMBER, type(None))
# Version 2 only.
ROUND_FIELDS = {"round": int, "position": int, "frames": int, "duration_s": _NUMBER, "fps": _NUMBER,
                "frame_ms": dict, "passes_ms": dict, "host_ms": _NUMBER}
ACROSS_ROUNDS_FIELDS = {"statistic": str, "rounds": int, "median_ms": _NUMBER, "ci_low_ms": _OPTIONAL_NUMBER,
                        "ci_high_ms": _OPTIONAL_NUMBER, "ci_level": _OPTIONAL_NUMBER,
                        "ci_method": (str, type(None)), "cv": _OPTIONAL_NUMBER}
BUSY_FIELDS = {"wall_s": _NUMBER, "cpus": int, "own_cpu_s": _NUMBER, "other_cpu_s": _OPTIONAL_NUMBER,
               "other_cpu_share": _OPTIONAL_NUMBER}


def build_document(*, tessera_version: str, created: str, device: dict, settings: dict,
                   results: list[dict], gl_debug: dict, warnings: list[str] | None = None) -> dict:
    return {"schema": SCHEMA, "tessera_version": tessera_version, "created": created, "device": device,
            "settings": settings, "results": results, "gl_debug": gl_debug, "warnings": list(warnings or [])}


class _Invalid(Exception):
    pass


def validate_bench_json(obj, source: str | os.PathLike = "results") -> dict:
    """Return `obj` if it is a tessera.bench/1 or /2 document, else raise TesseraError(source, why)."""
    try:
        _check_document(obj)
    except _Invalid as why:
        schema = obj.get("schema") if isinstance(obj, dict) else None
        named = schema if schema in READABLE_SCHEMAS else SCHEMA
        raise TesseraError(source, f"not a valid {named} result: {why}") from None
    return obj


def _check_document(obj) -> None:
    if not isinstance(obj, dict):
        raise _Invalid(f"expected a JSON object, found {type(obj).__name__}")
    schema = obj.get("schema")
    if not isinstance(schema, str):
        raise _Invalid('no "schema" field; is this a tessera benchmark result?')
    if schema not in READABLE_SCHEMAS:
        if schema.startswith(SCHEMA_FAMILY):
            raise _Invalid(f"schema {schema!r} is not one this tessera reads ({', '.join(map(repr, READABLE_SCHEMAS))})")
        raise _Invalid(f"schema {schema!r} is not a tessera benchmark result")
    version2 = schema == SCHEMA
    _check_fields(obj, {"tessera_version": str, "device": dict, "settings": dict, "results": list,
                        "gl_debug": dict, **({"warnings": list} if version2 else {})}, "")
    _check_fields(obj["device"], DEVICE_FIELDS, "device.")
    _check_fields(obj["gl_debug"], GL_DEBUG_FIELDS, "gl_debug.")
    _check_settings(obj["settings"], version2)
    if version2:
        _check_fields(obj["device"], {"busy": dict}, "device.")
        _check_fields(obj["device"]["busy"], BUSY_FIELDS, "device.busy.")
        if not all(isinstance(w, str) for w in obj["warnings"]):
            raise _Invalid("warnings must be a list of lines")
    if not obj["results"]:
        raise _Invalid("results is empty")
    names = set()
    for i, result in enumerate(obj["results"]):
        _check_result(result, f"results[{i}].")
        if version2:
            _check_rounds(result, obj["settings"]["repeat"], f"results[{i}].")
        if result["config"] in names:
            raise _Invalid(f"results[{i}].config {result['config']!r} appears twice")
        names.add(result["config"])


def _check_settings(settings: dict, version2: bool) -> None:
    _check_fields(settings, SETTINGS_FIELDS, "settings.")
    if version2:
        _check_fields(settings, {"repeat": int}, "settings.")
        if settings["repeat"] < 1:
            raise _Invalid("settings.repeat must be at least 1")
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
    _check_frame_ms(result, where)
    _check_fields(result["gl_debug"], GL_DEBUG_FIELDS, f"{where}gl_debug.")


def _check_frame_ms(result: dict, where: str) -> None:
    """frame_ms and passes_ms of a result or of one of its rounds."""
    _check_fields(result["frame_ms"], {k: _NUMBER for k in FRAME_MS_KEYS}, f"{where}frame_ms.")
    _check_fields(result["passes_ms"], {k: _NUMBER for k in PASS_NAMES}, f"{where}passes_ms.")
    frame = result["frame_ms"]
    ordered = [frame[k] for k in ("min", "p50", "p95", "p99", "max")]
    if any(later < earlier for earlier, later in zip(ordered, ordered[1:])) or frame["min"] < 0:
        raise _Invalid(f"{where}frame_ms must satisfy 0 <= min <= p50 <= p95 <= p99 <= max")


def _check_rounds(result: dict, repeat: int, where: str) -> None:
    _check_fields(result, {"rounds": list, "across_rounds": dict}, where)
    rounds = result["rounds"]
    if len(rounds) != repeat:
        raise _Invalid(f"{where}rounds has {len(rounds)} entries, settings.repeat says {repeat}")
    for j, round_result in enumerate(rounds):
        inner = f"{where}rounds[{j}]."
        if not isinstance(round_result, dict):
            raise _Invalid(f"{inner[:-1]} must be an object")
        _check_fields(round_result, ROUND_FIELDS, inner)
        if round_result["frames"] < 1 or round_result["duration_s"] <= 0 or round_result["fps"] <= 0:
            raise _Invalid(f"{inner}frames, duration_s and fps must be positive")
        _check_frame_ms(round_result, inner)
    summary = result["across_rounds"]
    _check_fields(summary, ACROSS_ROUNDS_FIELDS, f"{where}across_rounds.")
    if summary["rounds"] != repeat:
        raise _Invalid(f"{where}across_rounds.rounds is {summary['rounds']}, settings.repeat says {repeat}")
    low, high = summary["ci_low_ms"], summary["ci_high_ms"]
    if (low is None) != (high is None) or (low is not None and not low <= summary["median_ms"] <= high):
        raise _Invalid(f"{where}across_rounds must satisfy ci_low_ms <= median_ms <= ci_high_ms")


def upgrade_v1(document: dict) -> dict:
    """A version 1 document seen as version 2: its single run becomes round 0 (no CI, no CV)."""
    if document.get("schema") != SCHEMA_V1:
        return document
    from tessera.bench.stability import across_rounds  # stability imports nothing from here

    upgraded = copy.deepcopy(document)
    upgraded["settings"]["repeat"] = 1
    upgraded.setdefault("warnings", [])
    for result in upgraded["results"]:
        only = {key: result[key] for key in ROUND_FIELDS if key in result}
        only.update(round=0, position=0, relative_cost=result["relative_cost"])
        result["rounds"] = [only]
        result["across_rounds"] = across_rounds([result["frame_ms"]["p50"]])
    return upgraded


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
    """A validated result file in the version 2 shape (version 1 files upgraded in memory)."""
    return upgrade_v1(validate_bench_json(read_json(path), Path(path)))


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
               "primitives", "host_ms", "relative_cost", "timing", "gl_errors", "gl_warnings",
               "rounds", "median_ms", "ci_low_ms", "ci_high_ms", "ci_level", "cv")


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
                         r["gl_debug"]["errors"], r["gl_debug"]["warnings"],
                         *_across_rounds_cells(r)])
    return out.getvalue()


def _across_rounds_cells(result: dict) -> list[str]:
    summary = result.get("across_rounds")
    if summary is None:  # a version 1 document not upgraded
        return ["1", _num(result["frame_ms"]["p50"]), "", "", "", ""]
    return [str(summary["rounds"]), _num(summary["median_ms"]),
            *(_num(summary[k]) if summary[k] is not None else "" for k in ("ci_low_ms", "ci_high_ms", "ci_level", "cv"))]


def _num(value: float) -> str:
    return f"{value:.6g}"
