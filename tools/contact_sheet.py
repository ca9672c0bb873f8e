"""A contact sheet from a Godot Movie Maker PNG sequence: every k-th frame, scaled, in a grid
with its time under it (results/game/).
    python tools/contact_sheet.py FRAMES_DIR OUT.png --every 15 --fps 60 [--columns 4]
        [--width 480] [--title TEXT]"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from PIL import Image, ImageDraw


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("frames", type=Path)
    p.add_argument("out", type=Path)
    p.add_argument("--every", type=int, default=15)
    p.add_argument("--fps", type=float, default=60.0)
    p.add_argument("--columns", type=int, default=4)
    p.add_argument("--width", type=int, default=480)
    p.add_argument("--skip", type=int, default=0, help="frames to leave out at the start")
    p.add_argument("--count", type=int, default=16, help="pictures on the sheet")
    p.add_argument("--title", default="")
    a = p.parse_args(argv)
    files = sorted(a.frames.glob("*.png"))[a.skip::a.every][: a.count]
    if not files:
        print(f"contact_sheet: no PNG frames in {a.frames}", file=sys.stderr)
        return 2
    first = Image.open(files[0])
    w, h = a.width, round(first.height * a.width / first.width)
    rows = -(-len(files) // a.columns)
    top = 28 if a.title else 0
    sheet = Image.new("RGB", (a.columns * w, top + rows * (h + 18)), (24, 26, 30))
    draw = ImageDraw.Draw(sheet)
    if a.title:
        draw.text((8, 8), a.title, fill=(235, 235, 235))
    for k, f in enumerate(files):
        x, y = (k % a.columns) * w, top + (k // a.columns) * (h + 18)
        sheet.paste(Image.open(f).convert("RGB").resize((w, h), Image.LANCZOS), (x, y))
        t = (a.skip + k * a.every) / a.fps
        draw.text((x + 6, y + h + 3), f"t = {t:.2f} s", fill=(200, 200, 200))
    a.out.parent.mkdir(parents=True, exist_ok=True)
    if a.out.suffix.lower() in (".jpg", ".jpeg"):
        sheet.save(a.out, quality=85, optimize=True)
    else:
        sheet.save(a.out, optimize=True)
    print(f"contact_sheet: {len(files)} frames -> {a.out} ({sheet.width}x{sheet.height})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
