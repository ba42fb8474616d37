#!/usr/bin/env python3
"""Checks that a file is a whole, valid PNG of the expected size that shows given colours.

Usage: check_png.py FILE WIDTH HEIGHT [R,G,B ...]

Valid means: the PNG signature; chunks whose CRCs are right; IHDR first with WIDTH x HEIGHT,
8-bit RGB (colour type 2: what OpenCV writes for a 3-channel image), no interlace; IEND last;
the IDAT stream inflates to exactly HEIGHT rows of 1 + 3 * WIDTH bytes and every row's filter
type is 0..4. Each R,G,B given must be the exact colour of at least one pixel (render.h: body
interiors are exactly the configured colour), which shows the snapshot drew the world.
Exit status 0 when all holds; otherwise 1 with the reason. Standard library only.
"""
import struct
import sys
import zlib


def fail(why):
    print(f"check_png: {sys.argv[1]}: {why}", file=sys.stderr)
    sys.exit(1)


def chunks(data):
    at = 8
    while at < len(data):
        if at + 8 > len(data):
            fail(f"truncated chunk header at byte {at}")
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        if len(body) != length or at + 12 + length > len(data):
            fail(f"chunk {kind!r} at byte {at} runs past the end of the file")
        (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
        if zlib.crc32(kind + body) != crc:
            fail(f"chunk {kind!r} at byte {at} has a wrong CRC")
        yield kind, body
        at += 12 + length


def unfilter(raw, width, height):
    """The RGB bytes of every row (PNG filters 0-4, 3 bytes per pixel)."""
    stride, bpp = 3 * width, 3
    prev = bytearray(stride)
    rows = []
    for y in range(height):
        line = raw[y * (stride + 1):(y + 1) * (stride + 1)]
        ftype, cur = line[0], bytearray(line[1:])
        if ftype > 4:
            fail(f"row {y} has filter type {ftype}")
        for i in range(stride):
            a = cur[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if ftype == 1:
                cur[i] = (cur[i] + a) & 0xFF
            elif ftype == 2:
                cur[i] = (cur[i] + b) & 0xFF
            elif ftype == 3:
                cur[i] = (cur[i] + ((a + b) >> 1)) & 0xFF
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                cur[i] = (cur[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        rows.append(bytes(cur))
        prev = cur
    return rows


def main():
    if len(sys.argv) < 4:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    path, want_w, want_h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    colours = [tuple(int(v) for v in c.split(",")) for c in sys.argv[4:]]
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        fail(f"cannot read: {e}")
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail("no PNG signature")
    found = list(chunks(data))
    if not found or found[0][0] != b"IHDR":
        fail("the first chunk is not IHDR")
    if found[-1][0] != b"IEND":
        fail("the last chunk is not IEND")
    w, h, depth, colour_type, _, _, interlace = struct.unpack(">IIBBBBB", found[0][1])
    if (w, h) != (want_w, want_h):
        fail(f"is {w} x {h}, expected {want_w} x {want_h}")
    if (depth, colour_type, interlace) != (8, 2, 0):
        fail(f"bit depth {depth}, colour type {colour_type}, interlace {interlace}: expected 8-bit RGB, no interlace")
    raw = zlib.decompress(b"".join(body for kind, body in found if kind == b"IDAT"))
    if len(raw) != h * (1 + 3 * w):
        fail(f"image data inflates to {len(raw)} bytes, expected {h * (1 + 3 * w)}")
    if colours:
        pixels = set()
        for row in unfilter(raw, w, h):
            pixels.update(row[i:i + 3] for i in range(0, len(row), 3))
        for c in colours:
            if bytes(c) not in pixels:
                fail(f"no pixel has the colour {c}")
    print(f"check_png: {path}: valid PNG, {w} x {h} RGB" + (f", shows {colours}" if colours else ""))


main()
