"""Workspace test: the coverage demo's launch set, shortened to the storeroom, covers it and finds an unmapped box."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from rki_sim_bridge.bags import Bag
from rki_sim_bridge.golden import COVERAGE_BOX, COVERAGE_START

pytestmark = pytest.mark.ros
REPO = Path(__file__).resolve().parents[1]
LAUNCH = REPO / "src" / "rki_sim_bridge" / "launch" / "coverage_demo.yaml"
START = str(COVERAGE_START)   # the golden coverage bag's start and unmapped box


def test_storeroom_is_covered_around_an_unmapped_box(ros_domain, tmp_path):
    """Every reachable cell is driven, the box not on the map is found in the scans, no bumper contact."""
    bag_dir, summary = tmp_path / "bag", tmp_path / "summary.json"
    proc = subprocess.run(
        [sys.executable, "-m", "rki_sim_bridge.launcher", str(LAUNCH),
         "--set", f"recorder.output={bag_dir}", "--set", f"coverage_demo.summary_file={summary}",
         "--set", "coverage_demo.region=Storeroom", "--set", "mobile_sim.speed_factor=3.0",
         "--set", f"mobile_sim.start_pose={START}", "--set", f"fusion.initial_pose={START}",
         "--set", f"mobile_sim.extra_obstacles={COVERAGE_BOX}"],
        cwd=REPO, capture_output=True, text=True, timeout=600)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    s = json.loads(summary.read_text())
    assert s["done"] and s["collisions"] == 0, s
    assert s["cells_covered"] == s["cells_reachable"] and s["cells_reachable"] > 60, s
    assert s["swept_free_area_fraction"] > 0.75, s
    assert "obstacle found in cells" in out or "taken as blocked" in out, "the unmapped box was never found"
    bag = Bag(bag_dir)
    for topic in ("/coverage_path", "/coverage_progress", "/cmd_vel", "/ground_truth", "/scan"):
        assert topic in bag.topics and bag.topics[topic].message_count > 0, topic
