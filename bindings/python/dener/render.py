"""Rendering through libdener_render (offscreen OpenCV; optional).

    img = dener.render_snapshot(world, width=400, height=400, title="kNN")  # (H, W, 3) uint8
    dener.render_snapshot_png(world, "snap.png", show_edges=False)

Options are RenderOptions fields by keyword (or options=RenderOptions(...)). Errors carry
dener_render_last_error()'s message. If libdener_render cannot be found, every function here
raises RenderUnavailable (the rest of the package works without it).
"""
from __future__ import annotations

import ctypes as C
from typing import TYPE_CHECKING, Any, Dict, Optional, Union

import numpy as np

from . import _lib
from . import _records as R
from . import _structs as S
from ._arrays import address
from ._handle import OwnedHandle
from .config import RenderOptions
from .errors import InvalidArgument
from .world import World

if TYPE_CHECKING:
    from ._arrays import UInt8Array
    from ._lib import PathArg

# Options: a RenderOptions, a dict of its fields, or None (the defaults), with keyword overrides.
Options = Union[RenderOptions, Dict[str, Any], None]


def available() -> bool:
    """Whether libdener_render can be loaded."""
    try:
        _lib.render_lib()
        return True
    except _lib.LibraryError:
        return False


def _options(options: Options, overrides: Dict[str, Any]) -> RenderOptions:
    return RenderOptions._coerce(options, overrides)


def _world_handle(world: Any) -> int:
    if not isinstance(world, World):
        inner = getattr(world, "world", None)  # a ParallelEnv renders its world
        if not isinstance(inner, World):
            raise TypeError("expected a dener.World or a ParallelEnv, not %s" % type(world).__name__)
        world = inner
    return world.handle


def _image_buffer(opts: RenderOptions, out: Optional[UInt8Array]) -> UInt8Array:
    shape = (opts.height, opts.width, 3)
    if out is None:
        return np.empty(shape, dtype=np.uint8)
    if not isinstance(out, np.ndarray) or out.dtype != np.uint8 or out.shape != shape or \
            not out.flags.c_contiguous or not out.flags.writeable:
        raise InvalidArgument("out must be a writeable C-contiguous uint8 array of shape %s" % (shape,))
    return out


def render_snapshot(world: Any, options: Options = None, out: Optional[UInt8Array] = None,
                    **overrides: Any) -> UInt8Array:
    """The world's current state as an (height, width, 3) uint8 RGB image, top row first,
    drawn by dener_render_snapshot_rgb straight into the returned array (or into `out`, a
    matching uint8 array, reused without allocating)."""
    lib = _lib.render_lib()
    opts = _options(options, overrides)
    img = _image_buffer(opts, out)
    lib.dener_render_snapshot_rgb(_world_handle(world), C.byref(opts.c), address(img), img.size)
    return img


def render_snapshot_png(world: Any, path: PathArg, options: Options = None, **overrides: Any) -> None:
    """Draw the current state into a PNG file (written whole or not at all)."""
    lib = _lib.render_lib()
    opts = _options(options, overrides)
    lib.dener_render_snapshot_png(_world_handle(world), C.byref(opts.c), _lib.path_arg(path))


def render_layout(world: Any, options: Options = None, **overrides: Any) -> R.RenderLayout:
    """RenderLayout: the pixel geometry (pixels_per_metre, centre, scale bar) for this world."""
    lib = _lib.render_lib()
    opts = _options(options, overrides)
    layout = S.sized(S.RenderLayout)
    lib.dener_render_layout_get(_world_handle(world), C.byref(opts.c), C.byref(layout))
    return R.to_record(R.RenderLayout, layout)


def mp4_supported() -> bool:
    """Whether this OpenCV can write MP4 (else .mp4 videos fall back to MJPG AVI)."""
    s = C.c_int32()
    _lib.render_lib().dener_render_video_mp4_supported_get(C.byref(s))
    return bool(s.value)


class Recorder(OwnedHandle):
    """An episode's frames, drawn as a trajectory image or a video:
    ``rec = Recorder(world, width=400); rec.capture(world) ...; rec.video("run.mp4", fps=10)``."""

    _kind, _destroy = "Recorder", "dener_render_recorder_destroy"

    def __init__(self, world: Any, options: Options = None, **overrides: Any) -> None:
        self._h = None
        lib = _lib.render_lib()
        self._opts = _options(options, overrides)
        h = C.c_void_p()
        lib.dener_render_recorder_create(_world_handle(world), C.byref(self._opts.c), C.byref(h))
        self._lib, self._h = lib, h.value

    def capture(self, world: Any) -> None:
        """Store the world's current state as the next frame."""
        self._lib.dener_render_recorder_capture(self.handle, _world_handle(world))

    def __len__(self) -> int:
        n = C.c_int64()
        self._lib.dener_render_recorder_frame_count_get(self.handle, C.byref(n))
        return n.value

    def clear(self) -> None:
        """Drop every stored frame (the options stay)."""
        self._lib.dener_render_recorder_clear(self.handle)

    def frame(self, index: int, out: Optional[UInt8Array] = None) -> UInt8Array:
        """Frame `index` drawn as a snapshot, (H, W, 3) uint8."""
        img = _image_buffer(self._opts, out)
        self._lib.dener_render_recorder_frame_rgb(self.handle, int(index), address(img), img.size)
        return img

    def trajectory(self, out: Optional[UInt8Array] = None) -> UInt8Array:
        """The trajectory image of the stored frames (fading tails), (H, W, 3) uint8."""
        img = _image_buffer(self._opts, out)
        self._lib.dener_render_recorder_trajectory_rgb(self.handle, address(img), img.size)
        return img

    def trajectory_png(self, path: PathArg) -> None:
        """Draw the trajectory image of the stored frames into a PNG file."""
        self._lib.dener_render_recorder_trajectory_png(self.handle, _lib.path_arg(path))

    def video(self, path: PathArg, fps: float = 10.0) -> str:
        """Write the frames as a video (.avi: MJPG; .mp4: MP4, or MJPG AVI at the .avi path when
        MP4 is unsupported). Returns the format used: "mp4" or "avi"."""
        fmt = C.c_int32()
        self._lib.dener_render_recorder_video(self.handle, _lib.path_arg(path), float(fps), C.byref(fmt))
        return {1: "mp4", 2: "avi"}.get(fmt.value, str(fmt.value))
