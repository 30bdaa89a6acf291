"""One module per technique; each owns its shader folder under tessera/shaders/.

The registry below is the single list of technique names used by the CLI, the viewer and the
benchmark matrix.
"""

TECHNIQUES = ("displacement", "lighting", "shadows", "normalmap", "text")
BENCH_TECHNIQUES = TECHNIQUES[:4]  # the thesis' combinations; text is an overlay
VIEWS = ("lit", "wireframe", "wireframe-only", "normals", "tesslevel", "shadowmap", "tbn")
NORMAL_PATHS = ("gs", "height")
