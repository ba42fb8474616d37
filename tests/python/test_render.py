"""Rendering through libdener_render: pixels at the places render.h's geometry puts bodies,
PNG files that decode to the RGB buffer, recorder frames, the renderer's error messages, and a
renderer found in the build tree from $DENER_LIBRARY (or $DENER_LIB_DIR) alone."""
import gc
import os
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

import dener

pytestmark = pytest.mark.usefixtures("render_lib")

PLAIN = dict(width=200, height=160, margin=10, show_edges=False, show_cr_circles=False, show_scale_bar=False,
             show_legend=False, show_arena=False, show_time=False, highlight_evader=False)


def placed_world():
    w = dener.World(n_pursuers=2, n_obstacles=1)
    w.set_state(agent_pos=[[-0.5, 0.4], [0.5, 0.4], [0.0, -0.5]], obstacle_pos=[[0.5, -0.5]])
    return w


def pixel(x, y, W, H, m, half):
    # render.h: s = (min(W, H) - 2m) / (2h); u = (W - 1)/2 + s x, v = (H - 1)/2 - s y.
    s = (min(W, H) - 2 * m) / (2 * half)
    return int(round((H - 1) / 2 - s * y)), int(round((W - 1) / 2 + s * x))


def test_bodies_are_drawn_where_the_geometry_says():
    w = placed_world()
    img = dener.render_snapshot(w, **PLAIN)
    assert img.shape == (160, 200, 3) and img.dtype == np.uint8
    opts = dener.RenderOptions()
    half = 1.1 * w.config.arena_half_size  # view_half_size 0: 1.1 L
    layout = dener.render_layout(w, **PLAIN)
    assert layout.pixels_per_metre == pytest.approx((160 - 20) / (2 * half))
    assert (layout.width, layout.height) == (200, 160)
    expect = {(-0.5, 0.4): opts.pursuer_rgb, (0.5, 0.4): opts.pursuer_rgb, (0.0, -0.5): opts.evader_rgb,
              (0.5, -0.5): opts.obstacle_rgb}
    for (x, y), rgb in expect.items():
        r, c = pixel(x, y, 200, 160, 10, half)
        assert tuple(img[r, c]) == rgb, (x, y)
    assert tuple(img[2, 2]) == opts.background_rgb  # the margin is background
    assert tuple(img[80, 100]) == opts.background_rgb  # nothing at the centre
    # Colours are options.
    blue = dener.render_snapshot(w, pursuer_rgb=(0, 0, 255), background_rgb=(10, 20, 30), **PLAIN)
    assert tuple(blue[pixel(-0.5, 0.4, 200, 160, 10, half)]) == (0, 0, 255)
    assert tuple(blue[2, 2]) == (10, 20, 30)


def test_out_buffer_is_drawn_into_without_a_new_array():
    w = placed_world()
    out = np.zeros((160, 200, 3), dtype=np.uint8)
    got = dener.render_snapshot(w, out=out, **PLAIN)
    assert got is out and out.any()
    np.testing.assert_array_equal(out, dener.render_snapshot(w, **PLAIN))
    with pytest.raises(dener.InvalidArgument, match=r"out must be .* shape \(160, 200, 3\)"):
        dener.render_snapshot(w, out=np.zeros((10, 10, 3), dtype=np.uint8), **PLAIN)


def decode_png(data):
    """A minimal PNG reader (8-bit RGB, no interlace), independent of the renderer."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    width, height, depth, color, _, _, interlace = ihdr
    assert (depth, color, interlace) == (8, 2, 0)
    raw = zlib.decompress(idat)
    stride = width * 3
    out = np.zeros((height, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        f, line = raw[y * (stride + 1)], np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        row = np.zeros(stride, dtype=np.int32)
        for i in range(stride):
            a = row[i - 3] if i >= 3 else 0
            b, c = prev[i], (prev[i - 3] if i >= 3 else 0)
            if f == 0:
                pred = 0
            elif f == 1:
                pred = a
            elif f == 2:
                pred = b
            elif f == 3:
                pred = (a + b) // 2
            else:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            row[i] = (line[i] + pred) & 0xFF
        out[y], prev = row, row
    return out.reshape(height, width, 3).astype(np.uint8)


def test_png_file_holds_the_same_pixels(tmp_path):
    w = placed_world()
    small = dict(PLAIN, width=48, height=40, margin=4)
    dener.render_snapshot_png(w, tmp_path / "snap.png", **small)
    np.testing.assert_array_equal(decode_png((tmp_path / "snap.png").read_bytes()),
                                  dener.render_snapshot(w, **small))
    with pytest.raises(dener.IoError, match="no_such_dir"):
        dener.render_snapshot_png(w, tmp_path / "no_such_dir" / "x.png")


def test_options_errors_carry_the_renderers_message():
    w = placed_world()
    with pytest.raises(dener.InvalidArgument, match=r"dener_render_snapshot_rgb: opts->width = 3 is outside"):
        dener.render_snapshot(w, width=3)
    with pytest.raises(dener.InvalidArgument, match="width"):
        dener.RenderOptions(width=3).validate()
    with pytest.raises(dener.InvalidArgument, match="pursuer_rgb must have 3 values"):
        dener.RenderOptions(pursuer_rgb=(1, 2))
    with pytest.raises(dener.InvalidArgument, match=r"pursuer_rgb = 300 does not fit"):
        dener.RenderOptions(pursuer_rgb=(300, 0, 0))
    with pytest.raises(dener.InvalidArgument, match="show_edges = 2 must be True or False"):
        dener.RenderOptions(show_edges=2)
    with pytest.raises(TypeError, match="did you mean 'width'"):
        dener.render_snapshot(w, widht=100)


def test_options_come_from_the_renderers_reflection():
    # dener_render_options_field_info_get: the fields, flags, strings and docs are the library's.
    rows = dener.RenderOptions.describe()
    assert [r["name"] for r in rows] == dener.RenderOptions.fields()
    assert all(r["doc"] for r in rows)
    by_name = {r["name"]: r for r in rows}
    assert by_name["width"]["min"] == 16 and by_name["width"]["max"] == 8192
    assert by_name["pursuer_rgb"]["default"] == (214, 39, 40) and by_name["pursuer_rgb"]["count"] == 3
    assert by_name["title"]["default"] is None and by_name["title"]["max"] == 1023
    # The defaults it reports are the ones dener_render_options_default writes.
    opts = dener.RenderOptions()
    for r in rows:
        value = getattr(opts, r["name"])
        assert value == r["default"], r["name"]
    assert opts.show_edges is True and opts.title is None and opts.view_center == (0.0, 0.0)


def test_title_outlives_the_string_it_came_from():
    w = placed_world()
    opts = dener.RenderOptions(**PLAIN)
    opts.title = "".join(["pursuit ", "at t = 0"])  # a string nothing else refers to
    gc.collect()
    assert opts.title == "pursuit at t = 0"
    titled = dener.render_snapshot(w, options=opts)
    plain = dener.render_snapshot(w, **PLAIN)
    assert not np.array_equal(titled[:10], plain[:10])  # the top band has the text
    assert opts.copy().title == "pursuit at t = 0"


def test_recorder_frames_trajectory_and_video(tmp_path):
    w = placed_world()
    rec = dener.Recorder(w, **PLAIN)
    with pytest.raises(dener.StateError, match="frame"):
        rec.trajectory()
    snaps = []
    for _ in range(3):
        rec.capture(w)
        snaps.append(dener.render_snapshot(w, **PLAIN))
        w.step(np.ones((3, 2)))
    assert len(rec) == 3
    for i, s in enumerate(snaps):
        np.testing.assert_array_equal(rec.frame(i), s)  # a frame is drawn as its snapshot
    traj = rec.trajectory()
    assert traj.shape == (160, 200, 3) and not np.array_equal(traj, snaps[-1])
    assert rec.video(tmp_path / "run.avi", fps=5) == "avi"
    assert (tmp_path / "run.avi").read_bytes()[:4] == b"RIFF"
    rec.clear()
    assert len(rec) == 0
    rec.close()
    with pytest.raises(dener.StateError):
        len(rec)


# -- found without $DENER_RENDER_LIBRARY ----------------------------------------------------------

RENDERS = r"""
import os, sys
import numpy as np
import dener
from dener import _lib
w = dener.World(n_pursuers=2)
w.step(np.zeros((w.n_agents, 2)))
img = dener.render_snapshot(w, width=32, height=32, margin=2)
assert img.shape == (32, 32, 3) and img.any()
print(os.path.realpath(_lib.render_lib().path))
"""


def run_without_render_variable(**env):
    environ = {k: v for k, v in os.environ.items() if k not in ("DENER_LIBRARY", "DENER_RENDER_LIBRARY",
                                                                 "DENER_LIB_DIR")}
    environ.update(env)
    out = subprocess.run([sys.executable, "-c", RENDERS], env=environ, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def build_tree_libdener():
    path = os.environ.get("DENER_LIBRARY")
    if not path or not os.path.isfile(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(path))),
                                                   "CMakeCache.txt")):
        pytest.skip("$DENER_LIBRARY is not a build tree's libdener (ctest sets it to the build's)")
    return path


def test_render_from_the_build_tree_with_only_dener_library():
    # The README's `export DENER_LIBRARY=$PWD/build/default/capi/libdener.so.2`, nothing else.
    path = build_tree_libdener()
    expected = os.environ.get("DENER_RENDER_LIBRARY")
    found = run_without_render_variable(DENER_LIBRARY=path)
    assert os.sep + os.path.join("frontends", "render") + os.sep in found, found
    if expected:
        assert found == os.path.realpath(expected)


def test_render_from_the_build_tree_with_only_dener_lib_dir():
    path = build_tree_libdener()
    found = run_without_render_variable(DENER_LIB_DIR=os.path.dirname(os.path.realpath(path)))
    assert os.sep + os.path.join("frontends", "render") + os.sep in found, found
