"""Tiny line-plot PNG writer (pure numpy + zlib/struct; no matplotlib, no text).

:func:`line_plot` rasterises several curves into an RGB image with a frame
and light grid lines; :func:`write_png` encodes it (8-bit RGB, no filter).
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from typing import Sequence, Union

import numpy as np

__all__ = ['write_png', 'line_plot']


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
