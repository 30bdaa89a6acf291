"""`tessera demo`: the viewer with every technique on, or a headless render without a display."""

from __future__ import annotations

from pathlib import Path

from tessera.commands.args import add_render_arguments, add_target_fps_argument, finite_seconds

HELP = "open the viewer with all techniques (headless render to tessera-demo.png without a display)"
DEMO_PNG = "tessera-demo.png"


def add_arguments(parser) -> None:
    add_render_arguments(parser)
    parser.add_argument("--time", type=finite_seconds, default=3.0, metavar="T", help="orbit time of the headless image (default 3)")
    parser.add_argument("--out", default=DEMO_PNG, metavar="FILE.png", help=f"headless image (default {DEMO_PNG})")
    parser.add_argument("--headless", action="store_true", help="render the PNG even when a display exists")
    add_target_fps_argument(parser)


def run(args) -> int:
    from tessera.gl.window import display_available

    if display_available() and not args.headless:
        from tessera.viewer.app import run_viewer

        return run_viewer(_viewer_args(args))
    from tessera.commands.render import check_png_output, render_to_png

    check_png_output(Path(args.out))
    reason = "--headless" if args.headless else "no display"
    print(f"{reason}: rendering one frame headless instead of opening the viewer")
    path, renderer_name, msaa, lod = render_to_png(args, Path(args.out))
    print(f"wrote {path.resolve()} ({args.size[0]}x{args.size[1]}, {msaa}, techniques {args.techniques}, "
          f"lod {lod}, rendered by {renderer_name})")
    return 0


def _viewer_args(args):
    """The viewer's own defaults for what `demo` does not set (its flags are a superset)."""
    import argparse

    from tessera.commands import view

    parser = argparse.ArgumentParser()
    view.add_arguments(parser)
    defaults = vars(parser.parse_args([]))
    defaults.update({k: v for k, v in vars(args).items() if k in defaults})
    return argparse.Namespace(**defaults)
