"""`tessera bench --soak`: a CI-sized soak (a few seconds at 96x54) toggling techniques and
resizing the target must end with the GL objects it started with, no KHR_debug errors, and
resident memory within a small bound."""

import json
import subprocess
import sys

# llvmpipe's JIT and the allocator may keep a few MiB more after a resize cycle; a leak of a
# target or a texture per frame or per resize would exceed this within the soak.
RSS_GROWTH_BOUND_MIB = 24.0


def test_soak_leaks_nothing(tmp_path):
    out = tmp_path / "soak.json"
    done = subprocess.run([sys.executable, "-m", "tessera", "bench", "--soak", "5", "--size", "96x54",
                           "--lod", "fixed:2", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    soak = json.loads(out.read_text())
    assert soak["schema"] == "tessera.soak/1"
    assert soak["toggles"] >= 1 and soak["resizes"] >= 1 and soak["frames"] >= 3
    assert soak["gl_objects"]["end"] == soak["gl_objects"]["start"]
    assert soak["gl_objects"]["start"]["textures"] > 0 and soak["gl_objects"]["start"]["programs"] > 0
    assert soak["gl_debug"] == {"errors": 0, "warnings": 0}
    assert soak["rss_end_mib"] - soak["rss_start_mib"] < RSS_GROWTH_BOUND_MIB
    assert soak["rss_start_mib"] <= soak["rss_max_mib"] and soak["rss_end_mib"] <= soak["rss_max_mib"]
    assert "GL objects unchanged" in done.stdout
