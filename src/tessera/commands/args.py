"""Argument types shared by several sub-commands, so each is parsed (and refused) one way."""

from __future__ import annotations

import argparse
import re


def size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"(\d+)[xX](\d+)", text.strip())
    if not match:
        raise argparse.ArgumentTypeError(f"size must look like 640x360, not {text!r}")
    width, height = int(match.group(1)), int(match.group(2))
    if not (1 <= width <= 16384 and 1 <= height <= 16384):
        raise argparse.ArgumentTypeError(f"size {width}x{height} is outside 1..16384 per side")
    return width, height


def msaa(text: str) -> int:
    value = int(text) if text.isdigit() else -1
    if value not in (0, 1, 2, 4, 8, 16):
        raise argparse.ArgumentTypeError(f"msaa must be one of 0, 1, 2, 4, 8, 16, not {text!r}")
    return value


def add_render_arguments(parser, *, default_size: str = "1280x720") -> None:
    """The flags `render`, `view` and `bench` share, parsed the same way everywhere."""
    from tessera.passes import NORMAL_PATHS, TECHNIQUES, VIEWS
    from tessera.passes.ao import DEFAULT_INTENSITY, DEFAULT_RADIUS
    from tessera.renderer import RenderSettings

    defaults = RenderSettings()  # one source of truth for the defaults below

    parser.add_argument("--scene", metavar="FILE", help="scene file (.toml); default: the baked default scene")
    parser.add_argument("--techniques", default="all", metavar="LIST",
                        help=f"comma-separated: {','.join(TECHNIQUES)}, or all / none (default all)")
    parser.add_argument("--view", default="lit", choices=VIEWS, help="what to draw (default lit)")
    parser.add_argument("--lod", default=defaults.lod, metavar="POLICY",
                        help="displacement detail: parallax[:T] (default: per-pixel ray march, T height texels per step), "
                             "or tessellation: screen[:PX] (PX pixels per triangle edge), seed (the thesis' rule), fixed:N")
    parser.add_argument("--shadow-lod", default=defaults.shadow_lod, metavar="POLICY",
                        help=f"LOD policy of the shadow pass for tessellated --lod policies, screen:PX in shadow-map texels "
                             f"(default {defaults.shadow_lod}); `camera`: tessellate shadows as the camera sees. "
                             "With --lod parallax shadows are cast by the parallax shells")
    parser.add_argument("--normals", default=defaults.normals, choices=NORMAL_PATHS,
                        help="normals after displacement: gs (the thesis' geometry-shader face normals) or height "
                             f"(height-map derivatives, no geometry shader); default {defaults.normals}")
    parser.add_argument("--size", type=size, default=size(default_size), metavar="WxH", help=f"image size (default {default_size})")
    parser.add_argument("--msaa", type=msaa, default=defaults.msaa, metavar="N", help=f"multisampling: 0, 2, 4, 8 (default {defaults.msaa})")
    parser.add_argument("--shadow-map-size", type=int, default=None, metavar="N",
                        help="shadow map resolution (default: the scene file's, 2048 if it says none)")
    parser.add_argument("--no-pcf", action="store_true", help="single shadow-map lookup instead of PCF")
    parser.add_argument("--no-shadow-cache", action="store_true",
                        help="redraw every shadow map every frame (default: only when light, casters or settings change)")
    parser.add_argument("--ao-radius", type=float, default=DEFAULT_RADIUS, metavar="M",
                        help=f"ambient-occlusion sampling radius in world units (default {DEFAULT_RADIUS:g})")
    parser.add_argument("--ao-intensity", type=float, default=DEFAULT_INTENSITY, metavar="K",
                        help=f"ambient-occlusion strength, 0 (none) .. 10 (default {DEFAULT_INTENSITY:g})")


def settings_from_args(args, scene=None):
    """RenderSettings from the flags; shadow settings the flags leave open come from the scene."""
    from tessera.errors import TesseraError
    from tessera.renderer import RenderSettings, parse_techniques
    from tessera.passes.ao import DEFAULT_INTENSITY, DEFAULT_RADIUS
    from tessera.renderer import RenderSettings

    defaults = RenderSettings()  # one source of truth for the defaults below
    from tessera.scene.scene import ShadowSettings

    shadows = scene.shadows if scene is not None else ShadowSettings()
    map_size = args.shadow_map_size or shadows.map_size
    if not 16 <= map_size <= 16384:
        raise TesseraError("--shadow-map-size", f"{map_size} is outside 16..16384")
    shadow_lod = None if args.shadow_lod in (None, "camera") else args.shadow_lod
    return RenderSettings(techniques=parse_techniques(args.techniques), view=args.view, lod=args.lod,
                          shadow_lod=shadow_lod, normals=args.normals, msaa=args.msaa,
                          shadow_map_size=map_size, shadow_bias=shadows.depth_bias, shadow_slope_bias=shadows.slope_bias,
                          shadow_darkening=shadows.darkening, pcf=shadows.pcf and not args.no_pcf,
                          shadow_cache=not getattr(args, "no_shadow_cache", False),
                          ao_radius=getattr(args, "ao_radius", DEFAULT_RADIUS),
                          ao_intensity=getattr(args, "ao_intensity", DEFAULT_INTENSITY))


def scene_from_args(args):
    """The scene file given, or the baked default scene (baked on first use)."""
    if args.scene:
        from tessera.scene.loader import load_scene

        return load_scene(args.scene)
    from tessera.assets.bake import default_scene_path
    from tessera.scene.loader import load_scene

    return load_scene(default_scene_path(bake_if_missing=True))
