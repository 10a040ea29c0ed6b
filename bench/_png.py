"""A tiny RGB rasteriser and PNG writer (numpy + zlib; matplotlib is not installed)."""
from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np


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


def save_png(path: Path, img: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image as a PNG file."""
    h, w, _ = img.shape
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    Path(path).write_bytes(png)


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
