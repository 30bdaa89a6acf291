"""One module per technique; each owns its shader folder under tessera/shaders/.

The registry below is the single list of technique names used by the CLI, the viewer and the
benchmark matrix. The first five are the seed's; `specular`, `pointlights`, `spotlights` and
`ao` are the thesis' future work (specular light, local lights with shadows, ambient occlusion).
"""

TECHNIQUES = ("displacement", "lighting", "shadows", "normalmap", "text",
              "specular", "pointlights", "spotlights", "ao")
BENCH_TECHNIQUES = TECHNIQUES[:4]  # the thesis' combinations; text is an overlay
FUTURE_TECHNIQUES = TECHNIQUES[5:]  # the thesis' future work, benchmarked alone and together
VIEWS = ("lit", "wireframe", "wireframe-only", "normals", "tesslevel", "shadowmap", "tbn", "ao")
NORMAL_PATHS = ("gs", "height")
