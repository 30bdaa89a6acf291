"""Distance fog: a worked example of a tessera technique, loaded from outside the package.

    tessera view --technique-path examples/techniques --techniques all

docs/writing-a-technique.md walks through it line by line. Exponential-squared fog: the share
of a surface's light that reaches the camera through the fog falls as exp(-(k d)^2) with the
distance d, k the density; the rest of the pixel is the fog's colour. One output hook in
fog.glsl does it, so the lit pass' skeleton (shaders/lighting/lit.frag) is unchanged.
"""

from tessera.passes.technique import Setting, Technique, View

SKY = (0.55, 0.68, 0.85)  # tessera's background: far away, the fog fades into it


def fog_uniforms(frame) -> dict:
    """What fog.glsl reads: the density and colour of this frame's settings."""
    return {"u_fog_density": float(frame.settings.value("fog_density")),
            "u_fog_color": tuple(frame.settings.value("fog_color"))}


class Fog(Technique):
    name = "fog"
    summary = "exponential-squared distance fog over the lit image (the example of docs/writing-a-technique.md)"
    title = "Fog"
    short = "F"
    lit_files = ("fog.glsl",)
    hooks = {"output": "fog_output"}
    settings = (
        Setting("fog_density", 0.08, "fog density k per world unit: exp(-(k d)^2) of the light gets through",
                flag="--fog-density", low=0.0, high=10.0, panel_high=0.5, metavar="K"),
        Setting("fog_color", SKY, "the fog's colour, R,G,B in 0..1", flag="--fog-color", kind="color", metavar="R,G,B"),
    )
    views = (View("fog", "the fog alone: black where the light gets through, white where the fog hides it",
                  lit_hook="fog_view", lit_file="fog.glsl", lit_uniforms=fog_uniforms),)

    def bind(self, frame) -> dict:
        return fog_uniforms(frame)


TECHNIQUE = Fog
