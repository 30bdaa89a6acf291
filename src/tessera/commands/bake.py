"""`tessera bake`: generate the default scene (textures, meshes, font, scene file)."""

from __future__ import annotations

HELP = "bake the default scene (procedural textures, FBX columns, font atlas) into the cache or a folder"
DESCRIPTION = """Bake the default scene: stone-tile floor and brick wall textures (DDS with mipmaps),
fluted columns and walls as FBX, a bitmap-font atlas and the scene file that ties them together.

Without --out it goes to the cache ($TESSERA_CACHE, else $XDG_CACHE_HOME/tessera, else
~/.cache/tessera), where `tessera render` and friends find it; they also bake it on first use.
An up-to-date bake is kept unless --force. The path of the scene file is printed."""


def add_arguments(parser) -> None:
    parser.add_argument("--force", action="store_true", help="bake again even if an up-to-date bake exists")
    parser.add_argument("--out", metavar="DIR", help="bake into DIR (new, empty, or an earlier bake) instead of the cache")


def run(args) -> int:
    from tessera.assets.bake import bake

    scene_file = bake(out_dir=args.out, force=args.force, progress=True)
    print(scene_file)
    return 0
