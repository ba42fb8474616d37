"""The window of render_mode="human": libdener_render's image shown with pygame (SDL).

Not OpenCV's highgui: Debian's is built on Qt 5, which aborts the whole process when the X
display cannot be opened (even with DISPLAY set to a dead one), and an environment must not take
its user's training run down with it. SDL reports the same failure as an exception, which
becomes the warning of a _NoWindow: rendering then does nothing and says why, once.
"""
from __future__ import annotations

import os
import warnings
from typing import Any, Optional

import numpy as np


class _NoWindow:
    """Stands in for a window that could not be opened: show() warns once with the reason."""

    def __init__(self, reason: str):
        self.reason = reason
        self._warned = False

    def show(self, img: np.ndarray, frame_seconds: float) -> None:
        if not self._warned:
            warnings.warn("render_mode='human' shows nothing: " + self.reason, RuntimeWarning, stacklevel=3)
            self._warned = True

    def close(self) -> None:
        pass


class Window:
    """A pygame window that shows RGB images at a given frame rate."""

    def __init__(self, pygame: Any, title: str):
        self._pg = pygame
        self._title = title
        self._screen: Any = None
        self._clock = pygame.time.Clock()

    @staticmethod
    def open(title: str) -> "Window | _NoWindow":
        """A Window, or a _NoWindow saying why there can be none (no pygame, no display)."""
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        try:
            import pygame
        except ImportError:
            return _NoWindow("pygame is not importable (Debian: apt-get install python3-pygame)")
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or os.environ.get("SDL_VIDEODRIVER")):
            return _NoWindow("there is no display (DISPLAY and WAYLAND_DISPLAY are unset); "
                             "use render_mode='rgb_array' to get the images")
        try:
            pygame.display.init()
        except pygame.error as e:
            return _NoWindow("the display could not be opened: %s" % e)
        return Window(pygame, title)

    def show(self, img: np.ndarray, frame_seconds: float) -> None:
        """Draw img ((H, W, 3) uint8) and wait out the frame; closing the window stops showing."""
        pg = self._pg
        if self._screen is None:
            pg.display.init()  # again after a close()
            self._screen = pg.display.set_mode((img.shape[1], img.shape[0]))
            pg.display.set_caption(self._title)
        for event in pg.event.get():
            if event.type == pg.QUIT:
                self.close()
                return
        pg.surfarray.blit_array(self._screen, np.ascontiguousarray(img.swapaxes(0, 1)))
        pg.display.flip()
        self._clock.tick(1.0 / frame_seconds if frame_seconds > 0 else 0)

    @property
    def is_open(self) -> bool:
        """Whether the window is on screen."""
        return self._screen is not None

    def surface_rgb(self) -> Optional[np.ndarray]:
        """What the window shows now, (H, W, 3) uint8 (for tests), or None before the first show."""
        if self._screen is None:
            return None
        return np.ascontiguousarray(self._pg.surfarray.array3d(self._screen).swapaxes(0, 1))

    def close(self) -> None:
        """Close the window (a later show() opens it again)."""
        if self._screen is not None:
            self._pg.display.quit()
            self._screen = None
