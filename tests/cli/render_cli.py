#!/usr/bin/env python3
"""`dener render`, and the images `dener train` / `dener eval` leave in a run folder.

usage: render_cli.py DENER CONFIG WORKDIR

Pictures are checked by decoding them (a small PNG decoder below, zlib only): their size, and
that the pursuers' red and the evader's green really are drawn.
"""
import os
import shutil
import struct
import subprocess
import sys
import zlib

PURSUER = (214, 39, 40)  # render.h's default colours
EVADER = (44, 160, 44)


def expect(cond, what):
    if not cond:
        sys.exit(f"FAIL: {what}")


def run(dener, args, rc=0):
    cmd = [dener] + args
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    print(f"$ {' '.join(cmd)} -> {p.returncode}")
    if p.returncode != rc:
        print("--- stdout\n" + p.stdout + "--- stderr\n" + p.stderr)
        sys.exit(f"FAIL: exit status {p.returncode}, expected {rc}")
    return p


def decode_png(path):
    """(width, height, rows of RGB tuples) of an 8-bit RGB or RGBA, non-interlaced PNG."""
    with open(path, "rb") as f:
        data = f.read()
    expect(data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG")
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, color, _, _, interlace = ihdr
    expect(depth == 8 and color in (2, 6) and interlace == 0, f"{path}: unexpected PNG format {ihdr}")
    bpp = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if ftype == 1:
                line[x] = (line[x] + a) & 255
            elif ftype == 2:
                line[x] = (line[x] + b) & 255
            elif ftype == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[i:i + 3]) for i in range(0, stride, bpp)])
        prev = line
    return w, h, rows


def count(rows, rgb):
    return sum(px == rgb for row in rows for px in row)


def check_picture(path, size, where):
    w, h, rows = decode_png(path)
    expect((w, h) == (size, size), f"{where}: {path} is {w}x{h}, expected {size}x{size}")
    red, green = count(rows, PURSUER), count(rows, EVADER)
    print(f"  {path}: {w}x{h}, {red} pursuer-red and {green} evader-green pixels")
    # A body's interior, in exact colour, covers at least ~1/10^4 of an image whose view holds
    # the whole episode (its edge pixels are anti-aliased blends).
    expect(red > size * size // 20000, f"{where}: no pursuers drawn in {path}")
    expect(green > size * size // 40000, f"{where}: no evader drawn in {path} (the view must hold every agent)")


def main():
    dener, config, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    d = os.path.join(work, "run")

    # 1. dener train leaves a snapshot and a trajectory of evaluation episode 0.
    run(dener, ["train", config, "--out", d, "--set", "train.episodes=40", "--set", "train.learning_starts=200",
                "--set", "train.batch_size=64", "--set", "train.update_every=50", "--set", "eval.episodes=3"])
    for name in ("snapshot.png", "trajectory.png"):
        check_picture(os.path.join(d, name), 800, "dener train")

    # 2. dener eval draws them again (same episode: byte-identical pictures).
    before = {n: open(os.path.join(d, n), "rb").read() for n in ("snapshot.png", "trajectory.png")}
    for n in before:
        os.remove(os.path.join(d, n))
    p = run(dener, ["eval", d, "--episodes", "2"])
    expect("snapshot.png" in p.stdout, "dener eval does not say it wrote the snapshot")
    for n, data in before.items():
        expect(open(os.path.join(d, n), "rb").read() == data, f"dener eval's {n} differs from dener train's")

    # 3. dener render: each kind, the size option, determinism, and seeds that differ.
    s1, s2, s3 = (os.path.join(work, f) for f in ("s1.png", "s2.png", "s3.png"))
    run(dener, ["render", d, "--size", "320", "--out", s1])
    check_picture(s1, 320, "render snapshot")
    run(dener, ["render", d, "--size", "320", "--out", s2])
    expect(open(s1, "rb").read() == open(s2, "rb").read(), "the same episode rendered twice differs")
    run(dener, ["render", d, "--size", "320", "--out", s3, "--seed", "7"])
    expect(open(s1, "rb").read() != open(s3, "rb").read(), "another seed gives the same picture")
    t = os.path.join(work, "t.png")
    run(dener, ["render", d, "--what", "trajectory", "--size", "256", "--out", t])
    check_picture(t, 256, "render trajectory")
    expect(decode_png(t)[2] != decode_png(s1)[2], "trajectory and snapshot are the same picture")
    p = run(dener, ["render", d])  # the default: a snapshot in the run folder
    expect(os.path.exists(os.path.join(d, "render-snapshot-seed12345.png")), "default output missing: " + p.stdout)

    avi = os.path.join(work, "v.avi")
    p = run(dener, ["render", d, "--out", avi, "--size", "128"])
    with open(avi, "rb") as f:
        head = f.read(12)
    expect(head[:4] == b"RIFF" and head[8:12] == b"AVI ", f"{avi} is not an AVI file")
    expect("MJPG AVI" in p.stdout, "the video's format is not reported: " + p.stdout)
    mp4 = os.path.join(work, "v.mp4")
    p = run(dener, ["render", d, "--out", mp4, "--size", "128"])
    if "(MP4)" in p.stdout:
        with open(mp4, "rb") as f:
            expect(f.read(8)[4:8] == b"ftyp", f"{mp4} is not an MP4 file")
    else:
        expect("Motion-JPEG AVI instead" in p.stdout and os.path.exists(os.path.join(work, "v.avi")),
               "neither MP4 nor a reported AVI fallback: " + p.stdout)

    # 4. Errors: usage (exit 2) and run-time (exit 1), each with a message.
    p = run(dener, ["render", d, "--out", os.path.join(work, "x.jpg")], rc=2)
    expect("written as .png" in p.stderr, p.stderr)
    p = run(dener, ["render", d, "--what", "video", "--out", os.path.join(work, "x.png")], rc=2)
    expect(".mp4 or .avi" in p.stderr, p.stderr)
    p = run(dener, ["render", d, "--what", "mesh"], rc=2)
    p = run(dener, ["render", d, "--out", os.path.join(work, "no", "such", "dir", "x.png")], rc=1)
    expect("cannot write the snapshot" in p.stderr, p.stderr)
    p = run(dener, ["render", os.path.join(work, "no_such_run")], rc=1)
    expect("no_such_run" in p.stderr, p.stderr)
    print("PASS")


if __name__ == "__main__":
    main()
