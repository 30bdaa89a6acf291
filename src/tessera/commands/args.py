"""Argument types shared by several sub-commands, so each is parsed (and refused) one way."""

from __future__ import annotations

import argparse
import math
import re

from tessera.gl import MSAA_LEVELS

MAX_SIDE = 16384  # GL_MAX_RENDERBUFFER_SIZE on llvmpipe; the renderer checks its own again


def size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"(\d+)[xX](\d+)", text.strip())
    if not match:
        raise argparse.ArgumentTypeError(f"must look like 640x360 (width x height in pixels), not {text!r}")
    width, height = int(match.group(1)), int(match.group(2))
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
        raise argparse.ArgumentTypeError(f"{width}x{height} is outside 1..{MAX_SIDE} pixels per side")
    return width, height


def msaa(text: str) -> int:
    value = int(text) if text.isdigit() else -1
    if value not in MSAA_LEVELS:
        raise argparse.ArgumentTypeError(f"must be one of {', '.join(map(str, MSAA_LEVELS))} (samples per pixel; "
                                         f"0 is off), not {text!r}")
    return value


def finite_seconds(text: str) -> float:
    """A time along the orbit: any finite number of seconds (negative runs the orbit backwards)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, not {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds, not {text!r}")
    return value


def target_fps(text: str) -> float:
    """`--target-fps`: frames per second the viewer's render scale holds; 0 turns it off."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of frames per second (0: off), not {text!r}") from None
    if not math.isfinite(value) or value < 0 or 0 < value < 1 or value > 1000:
        raise argparse.ArgumentTypeError(f"must be 0 (off) or from 1 to 1000 frames per second, not {text!r}")
    return value


def add_target_fps_argument(parser) -> None:
    parser.add_argument("--target-fps", type=target_fps, metavar="FPS",
                        help="draw the 3D passes at a lower resolution (upscaled) to hold FPS frames per second; "
                             "0: always the window's size (default 20 on a software renderer, off on hardware "
                             "and with --frames); render and bench always draw the size asked for")


def add_render_arguments(parser, *, default_size: str = "1280x720", positional_file: bool = False) -> None:
    """The flags `render`, `view` and `bench` share, parsed the same way everywhere: the core
    ones here, then each registered technique's own (Technique.add_arguments), in a group each.
    `positional_file`: the scene or model may also be given as the first argument."""
    from tessera.passes import registry
    from tessera.gpu_materials import TEXTURE_FILTERS
    from tessera.passes.lighting import DISPATCH_MODES
    from tessera.renderer import RenderSettings

    defaults = RenderSettings()  # one source of truth for the defaults below

    if positional_file:
        parser.add_argument("file", nargs="?", metavar="FILE",
                            help="a scene file (.toml) or a model (.glb/.gltf/.fbx/.obj) to open; same as --scene")
    parser.add_argument("--scene", metavar="FILE",
                        help="scene file (.toml) or model (.glb/.gltf/.fbx/.obj); default: the baked default scene")
    parser.add_argument("--ground", action=argparse.BooleanOptionalAction, default=None,
                        help="a ground plane under the scene that receives its shadows (default: on for a model "
                             "opened directly, off for a scene file)")
    parser.add_argument("--no-file-lights", action="store_true",
                        help="a model's own lights (glTF KHR_lights_punctual, FBX lights) are ignored: the default "
                             "sun and ambient light it")
    parser.add_argument("--no-file-camera", action="store_true",
                        help="a model's own camera (glTF, FBX) is ignored: the camera orbits the model, framing it")
    parser.add_argument("--ignore-missing-textures", action="store_true",
                        help="a model's texture that is not found (or does not load) is listed and left out, "
                             "instead of stopping with its error")
    parser.add_argument("--techniques", default="all", metavar="LIST",
                        help=f"comma-separated: {','.join(registry.names())}, or all / none (default all)")
    parser.add_argument("--view", default="lit", choices=registry.view_names(), help="what to draw (default lit)")
    parser.add_argument("--size", type=size, default=size(default_size), metavar="WxH", help=f"image size (default {default_size})")
    parser.add_argument("--msaa", type=msaa, default=defaults.msaa, metavar="N",
                        help=f"multisampling: {', '.join(map(str, MSAA_LEVELS))} samples (0 off; default {defaults.msaa}); "
                             "the renderer may use another count, which the output says")
    parser.add_argument("--texture-filter", choices=TEXTURE_FILTERS, default=defaults.texture_filter,
                        help="material maps minified from two mip levels (trilinear) or the nearer one (bilinear: half "
                             "the texel fetches, mip-level seams may show); default auto: bilinear on software "
                             "renderers, trilinear on hardware (benchmarks/README.md)")
    parser.add_argument("--dispatch", choices=DISPATCH_MODES, default=defaults.dispatch,
                        help="how the lit pass switches techniques and debug views: variants (a program per set, "
                             "compiled once each; default, the faster frame) or subroutines (one program, GLSL "
                             "subroutine uniforms choose per draw, as the thesis did; benchmarks/README.md)")
    add_technique_path_argument(parser)
    for technique in registry.techniques():
        source = registry.source(technique.name)
        group = _TechniqueGroup(parser, f"technique {technique.name}" + (f" (from {source.where})" if source else ""),
                                technique.summary)
        try:
            technique.add_arguments(group, defaults)
        except argparse.ArgumentError as exc:  # a user's flag that another technique already has
            from tessera.errors import TesseraError

            raise TesseraError(source.where if source else technique.name, str(exc)) from None


class _TechniqueGroup:
    """An argument group made on a technique's first flag, so one without flags adds nothing
    to --help."""

    def __init__(self, parser, title: str, description: str):
        self.parser, self.title, self.description, self.group = parser, title, description, None

    def add_argument(self, *args, **kwargs):
        if self.group is None:
            self.group = self.parser.add_argument_group(self.title, self.description)
        return self.group.add_argument(*args, **kwargs)


def add_technique_path_argument(parser) -> None:
    """--technique-path: read by the CLI before this parser exists (passes/user.py), declared
    here so --help shows it and the parser accepts it."""
    parser.add_argument("--technique-path", action="append", default=[], metavar="DIR",
                        help="load your own techniques from DIR (DIR/NAME.py, or sub-folders NAME/NAME.py; "
                             "repeatable; also TESSERA_TECHNIQUE_PATH and the tessera.techniques entry points): "
                             "docs/writing-a-technique.md")


def settings_from_args(args, scene=None):
    """RenderSettings from the flags; what a flag leaves open comes from the scene file (the
    shadow settings) or the defaults."""
    from tessera.passes import registry
    from tessera.renderer import RenderSettings, parse_techniques

    values = {"techniques": parse_techniques(args.techniques), "view": args.view, "msaa": args.msaa,
              "dispatch": getattr(args, "dispatch", RenderSettings.dispatch),
              "texture_filter": getattr(args, "texture_filter", RenderSettings.texture_filter)}
    for technique in registry.techniques():
        values.update(technique.settings_from_args(args, scene))
    return RenderSettings.from_values(**values)


def scene_from_args(args):
    """The scene or model given (FILE or --scene), or the baked default scene (baked on first use)."""
    from tessera.assets.model_scene import ModelOptions, open_scene
    from tessera.errors import TesseraError

    positional, flag = getattr(args, "file", None), getattr(args, "scene", None)
    if positional and flag:
        raise TesseraError("--scene", f"give the scene once: FILE ({positional}) or --scene ({flag}), not both")
    options = ModelOptions(ground=getattr(args, "ground", None), use_file_lights=not getattr(args, "no_file_lights", False),
                           use_file_camera=not getattr(args, "no_file_camera", False))
    if positional or flag:
        scene = open_scene(positional or flag, options)
    else:
        from tessera.assets.bake import default_scene_path

        scene = open_scene(default_scene_path(bake_if_missing=True), options)
    scene.ignore_missing_textures = bool(getattr(args, "ignore_missing_textures", False))
    return scene


def print_notes(notes: list[str]) -> None:
    """What the scene's files ask for and tessera does not draw, once each, on stderr."""
    import sys

    for note in notes:
        print(f"tessera: note: {note}", file=sys.stderr)
