"""The table and the figure of ``./run.sh arm``: the five control structures on the lecture path.

    python -m rki_sim_bridge.arm_report OUTDIR

reads ``OUTDIR/<structure>.json`` (written by arm_demo_node, one run per
structure), prints the tool deviation per structure (max and rms [mm],
saturated steps) with the lecture's ordering checks, and writes
``OUTDIR/tool_deviation.png``: the deviation over time for every structure
(log scale, 1e-3 .. 1e4 mm; grid lines at each decade). Colours: feedforward
grey, axis red, axis_feedforward green, decoupled blue, linear_state orange.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from rki_sim_bridge.png import line_plot, write_png

STRUCTURES = ("feedforward", "axis", "axis_feedforward", "decoupled", "linear_state")
COLORS = {"feedforward": (150, 150, 150), "axis": (220, 40, 40), "axis_feedforward": (0, 160, 60),
          "decoupled": (30, 80, 230), "linear_state": (255, 150, 0)}


def main(argv: list[str] | None = None) -> int:
    """Entry point: print the table, write the figure; 1 if a structure's result is missing."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m rki_sim_bridge.arm_report OUTDIR", file=sys.stderr)
        return 2
    out = Path(args[0])
    results, missing = {}, []
    for s in STRUCTURES:
        f = out / f"{s}.json"
        try:
            results[s] = json.loads(f.read_text())
        except (OSError, ValueError) as exc:
            missing.append(f"{s} ({exc.__class__.__name__}: {exc})")
    print(f"{'structure':<18}{'max [mm]':>10}{'rms [mm]':>10}{'saturated':>11}")
    for s, r in results.items():
        print(f"{s:<18}{r['max_mm']:>10.3f}{r['rms_mm']:>10.3f}{r['saturated_steps']:>11}")
    for m in missing:
        print(f"{m}: no result", file=sys.stderr)
    if {"axis", "axis_feedforward", "decoupled"} <= set(results):
        r = results
        print(f"axis_feedforward far better than axis (< 0.2x): {r['axis_feedforward']['max_mm'] < 0.2 * r['axis']['max_mm']}")
        best = min(results, key=lambda k: results[k]["max_mm"] if math.isfinite(results[k]["max_mm"]) else math.inf)
        print(f"smallest maximum: {best} (the lecture: decoupled, axis_feedforward almost as good)")
    xs, ys, cs = [], [], []
    for s, r in results.items():
        d = np.array(r["deviation_mm"], dtype=float).reshape(-1, 2)
        if len(d) >= 2:
            xs.append(d[:, 0])
            ys.append(np.log10(np.clip(d[:, 1], 1e-3, 1e4)))
            cs.append(COLORS[s])
    if xs:
        write_png(out / "tool_deviation.png", line_plot(xs, ys, cs, (-3.0, 4.0), tuple(range(-2, 4))))
        print(f"wrote {out / 'tool_deviation.png'} (log10 of the deviation in mm over time)")
    return 1 if missing else 0


if __name__ == "__main__":
    raise SystemExit(main())
