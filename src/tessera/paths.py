"""Where tessera keeps files it can regenerate (the baked default scene).

One function so every part of tessera, and the tests, agree on the cache location; the tests
point $TESSERA_CACHE at a temporary folder so they never touch the user's ~/.cache.
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path:
    """$TESSERA_CACHE, else $XDG_CACHE_HOME/tessera, else ~/.cache/tessera (not created here)."""
    explicit = os.environ.get("TESSERA_CACHE")
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg:
        return Path(xdg).expanduser() / "tessera"
    return Path.home() / ".cache" / "tessera"
