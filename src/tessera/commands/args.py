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
