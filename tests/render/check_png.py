#!/usr/bin/env python3
"""Independent check of the PNG writer: decode its output with Python's zlib (not libpng).

Usage: check_png.py RENDER_TOOL WORKDIR
Checks signature, chunk CRCs (zlib.crc32), IHDR fields, zlib stream + Adler-32 (zlib.decompress),
undoes the PNG row filters and compares every pixel with the pattern, for both compressions.
"""
import os
import struct
import subprocess
import sys
import zlib


def pattern(width, height):
    """Same formula as pattern() in tools/render/render_tool.cpp."""
    out = bytearray(width * height * 3)
    for y in range(height):
        for x in range(width):
            i = (y * width + x) * 3
            out[i] = 200 if ((x // 8 + y // 8) % 2) else 30
            out[i + 1] = (x * y) & 0xFF
            h = ((x * 1103515245 + 12345) & 0xFFFFFFFF) ^ ((y * 2654435761) & 0xFFFFFFFF)
            out[i + 2] = (h >> 24) if x < width // 2 else 77
    return bytes(out)


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def decode(png):
    assert png[:8] == b"\x89PNG\r\n\x1a\n", "bad signature"
    pos, chunks = 8, []
    while pos < len(png):
        (length,) = struct.unpack(">I", png[pos:pos + 4])
        kind = png[pos + 4:pos + 8]
        payload = png[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", png[pos + 8 + length:pos + 12 + length])
        assert crc == zlib.crc32(kind + payload) & 0xFFFFFFFF, f"bad CRC in {kind!r}"
        chunks.append((kind, payload))
        pos += 12 + length
    assert chunks[0][0] == b"IHDR" and chunks[-1][0] == b"IEND", [c[0] for c in chunks]
    width, height, depth, color, comp, filt, interlace = struct.unpack(">IIBBBBB", chunks[0][1])
    assert (depth, color, comp, filt, interlace) == (8, 2, 0, 0, 0), chunks[0][1]
    raw = zlib.decompress(b"".join(p for k, p in chunks if k == b"IDAT"))  # checks Adler-32
    stride = width * 3
    assert len(raw) == height * (stride + 1), (len(raw), height, stride)
    pixels, prev = bytearray(), bytearray(stride)
    for y in range(height):
        ftype = raw[y * (stride + 1)]
        row = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = row[x - 3] if x >= 3 else 0
            b = prev[x]
            c = prev[x - 3] if x >= 3 else 0
            pred = [0, a, b, (a + b) // 2, paeth(a, b, c)][ftype]
            row[x] = (row[x] + pred) & 0xFF
        pixels += row
        prev = row
    return width, height, bytes(pixels)


def main():
    tool, workdir = sys.argv[1], sys.argv[2]
    os.makedirs(workdir, exist_ok=True)
    for width, height in [(1, 1), (37, 5), (300, 220)]:
        expected = pattern(width, height)
        for mode in ["none", "fast", "best"]:
            path = os.path.join(workdir, f"pattern_{mode}_{width}x{height}.png")
            subprocess.run([tool, "png-pattern", path, mode, str(width), str(height)], check=True)
            with open(path, "rb") as f:
                png = f.read()
            w, h, pixels = decode(png)
            assert (w, h) == (width, height), (w, h)
            assert pixels == expected, f"{path}: pixels differ from the pattern"
            print(f"ok {path}: {len(png)} bytes for {len(expected)} pixel bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
