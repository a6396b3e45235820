#!/usr/bin/env python3
"""Writes the bundled elevation map data/heightmaps/yard.{json,png,csv}: 2.4 m x 0.6 m at 1 cm
cells for the Tamaddoni 3-link hopper (legs of 0.2 m, hops of about 7 cm, risers up to about a
centimetre): gentle swells, an 8 mm ledge across x = 1.2 m, a pond of unknown cells (no
return from the sensor) for x in [0.75, 0.80) m across the middle, and a bank sloping 30 %
sideways beside the line y = 0.3 m for x > 1.6 m. The same heights three ways: the document
with its elevation inline, a 16-bit grey PNG (0 -> 0 m, 65535 -> 0.1 m, alpha 0 where
unknown) and a CSV grid (empty where unknown). Deterministic; rerun to regenerate.

Usage: python3 scripts/make-heightmap-example.py
"""

import json
import math
import pathlib
import struct
import zlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "data" / "heightmaps"
R = 0.01                # m per cell
ROWS, COLS = 240, 60    # along x (2.4 m), along y (0.6 m)
X0, Y0 = 0.0, 0.0       # the map's corner of smallest x and y
SCALE = 0.1             # m at grey 65535 in the PNG


def height(x, y):
    """The ground at a cell centre, None where unknown."""
    if 0.75 <= x < 0.80 and 0.2 <= y < 0.4:
        return None
    z = 0.003 * math.sin(2 * math.pi * x / 0.9) + 0.002 * math.sin(2 * math.pi * y / 0.5)
    if x >= 1.2:
        z += 0.008
    if x > 1.6 and y < 0.22:  # the bank: 30 % across the line, rising towards y = 0
        z += 0.3 * (0.22 - y)
    return z + 0.005


def grid():
    # grid_map's order: row i is x = X0 + (ROWS - i - 1/2) R, column j is y = Y0 + (COLS - j - 1/2) R.
    return [[height(X0 + (ROWS - i - 0.5) * R, Y0 + (COLS - j - 0.5) * R) for j in range(COLS)] for i in range(ROWS)]


def png_bytes(rows):
    raw = b""
    for row in rows:
        raw += b"\0"  # filter: none
        for z in row:
            grey, alpha = (0, 0) if z is None else (round(z / SCALE * 65535), 65535)
            raw += struct.pack(">HH", grey, alpha)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", COLS, ROWS, 16, 4, 0, 0, 0)  # 16-bit grey + alpha
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    rows = grid()
    doc = {"format": "slipstep.heightmap/1", "name": "yard",
           "_about": "Written by scripts/make-heightmap-example.py: swells, an 8 mm ledge at x = 1.2 m, a pond of "
                     "unknown cells at x 0.75-0.80 m, a 30 % side bank for x > 1.6 m, y < 0.22 m.",
           "resolution": R, "position": {"x": X0 + ROWS * R / 2, "y": Y0 + COLS * R / 2},
           "length": {"x": ROWS * R, "y": COLS * R},
           "layers": {"elevation": [[None if z is None else round(z, 6) for z in row] for row in rows]}}
    (OUT / "yard.json").write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    (OUT / "yard.png").write_bytes(png_bytes(rows))
    (OUT / "yard.csv").write_text("".join(",".join("" if z is None else f"{z:.6f}" for z in row) + "\n" for row in rows))
    png_doc = dict(doc, layers={"elevation": {"file": "yard.png", "min": 0.0, "max": SCALE}})
    png_doc["_about"] = "The yard map with its elevation in yard.png (16-bit grey, 0 to 10 cm; alpha 0: unknown)."
    (OUT / "yard_png.json").write_text(json.dumps(png_doc, indent=1) + "\n")
    csv_doc = dict(doc, layers={"elevation": {"file": "yard.csv"}})
    csv_doc["_about"] = "The yard map with its elevation in yard.csv (metres; empty: unknown)."
    (OUT / "yard_csv.json").write_text(json.dumps(csv_doc, indent=1) + "\n")
    print(f"wrote {OUT}/yard.json, yard.png, yard.csv, yard_png.json, yard_csv.json ({ROWS} x {COLS} cells)")


if __name__ == "__main__":
    main()
