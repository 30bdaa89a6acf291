"""`tessera render`: one frame, headless, to a PNG."""

from __future__ import annotations

from pathlib import Path

from tessera.commands.args import add_render_arguments

HELP = "render one frame headless (EGL) to a PNG"


def add_arguments(parser) -> None:
    add_render_arguments(parser)
    parser.add_argument("--time", type=float, default=0.0, metavar="T", help="seconds along the camera orbit (default 0)")
    parser.add_argument("--out", default="tessera.png", metavar="FILE.png", help="output PNG (default tessera.png)")


def run(args) -> int:
    path, renderer_name = render_to_png(args, Path(args.out))
    print(f"wrote {path} ({args.size[0]}x{args.size[1]}, rendered by {renderer_name})")
    return 0


def render_to_png(args, out: Path) -> tuple[Path, str]:
    """Render one frame as the flags say; returns the PNG's path and the GL renderer's name."""
    from tessera.commands.args import scene_from_args, settings_from_args
    from tessera.errors import TesseraError
    from tessera.gl.context import create_headless
    from tessera.gl.targets import OffscreenTarget
    from tessera.io import check_writable, write_png
    from tessera.renderer import Renderer

    if out.suffix.lower() != ".png":
        raise TesseraError(out, "the output must be a .png file")
    check_writable(out)  # before minutes of rendering, not after
    scene = scene_from_args(args)
    settings = settings_from_args(args, scene)
    glcontext = create_headless()
    renderer_name = glcontext.caps.renderer
    try:
        renderer = Renderer(glcontext, scene, settings)
        target = OffscreenTarget(glcontext.ctx, args.size, settings.msaa)
        renderer.render(target.fbo, target.size, args.time)
        pixels = target.read_rgb()
        if glcontext.debug.errors:
            raise TesseraError("OpenGL", f"{glcontext.debug.errors} KHR_debug error(s) while rendering: "
                               f"{glcontext.debug.recent[-1][1] if glcontext.debug.recent else ''}")
        target.release()
        renderer.release()
    finally:
        glcontext.release()
    return write_png(out, pixels), renderer_name
