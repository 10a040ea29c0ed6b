"""Tiny PNG figures without matplotlib (pure numpy + zlib/struct; no text).

* :func:`write_png` encodes an RGB image (8-bit, no filter);
* :func:`line_plot` rasterises curves over time with a frame and grid lines;
* :class:`Canvas` draws polygons, segments and polylines in world coordinates
  (maps, paths, trajectories); :func:`hstack` puts images side by side.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from typing import Sequence, Union

import numpy as np

__all__ = ['write_png', 'line_plot', 'Canvas', 'hstack']

def write_png(path: Union[str, Path], image: np.ndarray) -> None:
    """Write an RGB image as PNG.

    Args:
        path: Output file.
        image: uint8 array, shape (height, width, 3).
    """
    img = np.ascontiguousarray(image, dtype=np.uint8)
    h, w, _ = img.shape
    raw = b''.join(b'\x00' + img[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack('>I', len(data)) + tag + data + struct.pack('>I', zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
           + chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))
    Path(path).write_bytes(png)


def line_plot(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], colors: Sequence[tuple[int, int, int]],
              y_range: tuple[float, float], y_grid: Sequence[float] = (), size: tuple[int, int] = (900, 500),
              margin: int = 30) -> np.ndarray:
    """Rasterise curves (x, y) into an image; y outside ``y_range`` is clipped to the frame.

    Args:
        xs: x values per curve.
        ys: y values per curve (same lengths as xs).
        colors: RGB colour per curve.
        y_range: (y_min, y_max) mapped to the bottom / top of the frame.
        y_grid: y values of horizontal grid lines.
        size: (width, height) [px].
        margin: Frame margin [px]; a colour key is drawn in the top margin.

    Returns:
        uint8 image, shape (height, width, 3).
    """
    w, h = size
    img = np.full((h, w, 3), 255, dtype=np.uint8)
    x0, x1, y0, y1 = margin, w - margin, margin, h - margin
    x_min = min(float(np.min(x)) for x in xs)
    x_max = max(float(np.max(x)) for x in xs)
    lo, hi = y_range

    def to_px(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        px = x0 + (np.asarray(x) - x_min) / max(x_max - x_min, 1e-12) * (x1 - x0)
        py = y1 - (np.clip(np.asarray(y), lo, hi) - lo) / (hi - lo) * (y1 - y0)
        return px, py

    for g in y_grid:
        _, gy = to_px(np.array([x_min]), np.array([g]))
        img[int(round(gy[0])), x0:x1] = (220, 220, 220)
    img[y0:y1 + 1, [x0, x1]] = 0
    img[[y0, y1], x0:x1 + 1] = 0
    for k, (x, y, c) in enumerate(zip(xs, ys, colors)):
        px, py = to_px(x, y)
        # dense resampling along the polyline so that steep segments stay connected
        seg = np.maximum(1, np.ceil(np.hypot(np.diff(px), np.diff(py))).astype(int))
        idx = np.repeat(np.arange(len(seg)), seg)
        frac = np.concatenate([np.arange(s) / s for s in seg])
        qx = np.round(px[idx] + frac * np.diff(px)[idx]).astype(int)
        qy = np.round(py[idx] + frac * np.diff(py)[idx]).astype(int)
        for dy in (0, 1):
            img[np.clip(qy + dy, 0, h - 1), np.clip(qx, 0, w - 1)] = c
        kx = x0 + 10 + 40 * k
        img[8:20, kx:kx + 25] = c
    return img


class Canvas:
    """An RGB image with a world-to-pixel transform (y up in the world, down in the image).

    Args:
        bounds: World rectangle (xmin, ymin, xmax, ymax) [m].
        width: Image width [px]; the height follows the aspect ratio.
    """

    def __init__(self, bounds: tuple[float, float, float, float], width: int = 360) -> None:
        x0, y0, x1, y1 = bounds
        self.scale = (width - 1) / (x1 - x0)
        self.h = int(round((y1 - y0) * self.scale)) + 1
        self.w = width
        self.x0, self.y1 = x0, y1
        self.img = np.full((self.h, self.w, 3), 255, dtype=np.uint8)

    def _px(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        return (p[:, 0] - self.x0) * self.scale, (self.y1 - p[:, 1]) * self.scale

    def polygon(self, poly: np.ndarray, color: tuple[int, int, int]) -> None:
        """Fill a polygon (even-odd rule) given in world coordinates [m]."""
        cx, cy = self._px(poly)
        lo_x, hi_x = max(0, int(cx.min())), min(self.w - 1, int(cx.max()) + 1)
        lo_y, hi_y = max(0, int(cy.min())), min(self.h - 1, int(cy.max()) + 1)
        if lo_x > hi_x or lo_y > hi_y:
            return
        gx, gy = np.meshgrid(np.arange(lo_x, hi_x + 1) + 0.5, np.arange(lo_y, hi_y + 1) + 0.5)
        inside = np.zeros(gx.shape, dtype=bool)
        x0, y0 = cx, cy
        x1, y1 = np.roll(cx, -1), np.roll(cy, -1)
        for a, b, c, d in zip(x0, y0, x1, y1):
            if b == d:
                continue
            cond = (b > gy) != (d > gy)
            xc = a + (gy - b) * (c - a) / (d - b)
            inside ^= cond & (gx < xc)
        self.img[lo_y:hi_y + 1, lo_x:hi_x + 1][inside] = color

    def line(self, p: np.ndarray, q: np.ndarray, color: tuple[int, int, int], width: int = 1) -> None:
        """Draw a segment between world points p and q [m]."""
        (ax,), (ay,) = self._px(p)
        (bx,), (by,) = self._px(q)
        n = int(max(abs(bx - ax), abs(by - ay)) * 2) + 2
        t = np.linspace(0, 1, n)
        xs, ys = ax + t * (bx - ax), ay + t * (by - ay)
        r = width // 2
        for dx in range(-r, r + 1):
            for dy in range(-r, r + 1):
                ix = np.clip(np.round(xs + dx).astype(int), 0, self.w - 1)
                iy = np.clip(np.round(ys + dy).astype(int), 0, self.h - 1)
                self.img[iy, ix] = color

    def polyline(self, pts: np.ndarray, color: tuple[int, int, int], width: int = 1) -> None:
        """Draw a polyline of world points, shape (N, 2) [m]."""
        for p, q in zip(pts[:-1], pts[1:]):
            self.line(p, q, color, width)


def hstack(images: list[np.ndarray], gap: int = 6) -> np.ndarray:
    """Place images side by side on a white background with ``gap`` [px] between them."""
    h = max(i.shape[0] for i in images)
    w = sum(i.shape[1] for i in images) + gap * (len(images) - 1)
    out = np.full((h, w, 3), 255, dtype=np.uint8)
    x = 0
    for i in images:
        out[:i.shape[0], x:x + i.shape[1]] = i
        x += i.shape[1] + gap
    return out
