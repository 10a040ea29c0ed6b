"""The benchmarks' PNG helpers: the package's writer and canvas (:mod:`rki_sim_bridge.png`)."""
from __future__ import annotations

import sys
from pathlib import Path

try:
    import rki_sim_bridge  # noqa: F401
except ImportError:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src" / "rki_sim_bridge"))

from rki_sim_bridge.png import Canvas, hstack, write_png as save_png  # noqa: E402

__all__ = ["Canvas", "hstack", "save_png"]
