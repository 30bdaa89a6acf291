"""`tessera render`: one frame, headless, to a PNG."""

from __future__ import annotations

from pathlib import Path

from tessera.commands.args import add_render_arguments, finite_seconds

HELP = "render one frame headless (EGL) to a PNG"


def add_arguments(parser) -> None:
    add_render_arguments(parser, positional_file=True)
    parser.add_argument("--time", type=finite_seconds, default=0.0, metavar="T", help="seconds along the camera orbit (default 0)")
    parser.add_argument("--out", default="tessera.png", metavar="FILE.png", help="output PNG (default tessera.png)")
    parser.add_argument("--startup", action="store_true",
                        help="print where the time to the first frame went (imports, context, assets, shaders, frame)")


def run(args) -> int:
    from tessera.startup import StartupClock

    clock = StartupClock() if args.startup else None
    path, renderer_name, msaa, lod = render_to_png(args, Path(args.out), clock)
    print(f"wrote {path} ({args.size[0]}x{args.size[1]}, {msaa}, lod {lod}, rendered by {renderer_name})")
    if clock is not None:
        print(clock.line(renderer_name))
    return 0


def render_to_png(args, out: Path, clock=None) -> tuple[Path, str, str, str]:
    """Render one frame as the flags say; returns the PNG's path, the GL renderer's name, the
    MSAA the target really had (`MSAA 4x (asked 2x)`) and the LOD drawn with (what `auto` chose). `clock` (a StartupClock) is told where the time went."""
    stage = clock.stage if clock is not None else (lambda name: None)
    from tessera.commands.args import print_notes, scene_from_args, settings_from_args
    from tessera.passes.lighting import dispatch_notes
    from tessera.errors import TesseraError
    from tessera.gl.context import create_headless
    from tessera.gl.targets import OffscreenTarget, msaa_text
    from tessera.gpu_materials import texture_filter_text
    from tessera.io import write_png
    from tessera.renderer import Renderer

    stage("render imports")
    check_png_output(out)  # before minutes of rendering, not after
    scene = scene_from_args(args)
    settings = settings_from_args(args, scene)
    stage("scene file (bake check)")
    glcontext = create_headless()
    renderer_name = glcontext.caps.renderer
    stage("GL context")
    try:
        renderer = Renderer(glcontext, scene, settings)
        print_notes(renderer.gpu_scene.notes + dispatch_notes(settings))
        stage("renderer")
        if clock is not None:
            clock.split("renderer", renderer.startup_ms)
        target = OffscreenTarget(glcontext.ctx, args.size, settings.msaa, srgb=renderer.output_srgb)
        msaa = msaa_text(settings.msaa, target.samples_used)
        maps = texture_filter_text(settings.texture_filter, glcontext.caps.software)
        lod = f"{renderer.render(target.fbo, target.size, args.time).lod.label}, {maps}"
        glcontext.ctx.finish()
        stage("first frame")
        pixels = target.read_rgb()
        if glcontext.debug.errors:
            raise TesseraError("OpenGL", f"{glcontext.debug.errors} KHR_debug error(s) while rendering: "
                               f"{glcontext.debug.recent[-1][1] if glcontext.debug.recent else ''}")
        target.release()
        renderer.release()
    finally:
        glcontext.release()
    written = write_png(out, pixels)
    stage("readback + PNG")
    return written, renderer_name, msaa, lod


def check_png_output(out: Path) -> None:
    """A .png path that can be created: refused now, not after the frame."""
    from tessera.errors import TesseraError
    from tessera.io import check_writable

    if out.suffix.lower() != ".png":
        raise TesseraError(out, "the output must be a .png file")
    check_writable(out)
