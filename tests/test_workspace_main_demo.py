"""Workspace test: the main demo's launch set drives the lecture route and leaves a bag, a summary and a PNG."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from rki_sim_bridge.bags import Bag

pytestmark = pytest.mark.ros
REPO = Path(__file__).resolve().parents[1]
LAUNCH = REPO / "src" / "rki_sim_bridge" / "launch" / "mobile_demo.yaml"


def test_main_demo_reaches_room12_without_collision(ros_domain, tmp_path):
    """The set ends by itself with 0; summary, bag (line map, plans, the ride) and picture are written."""
    bag_dir, summary = tmp_path / "bag", tmp_path / "summary.json"
    proc = subprocess.run([sys.executable, "-m", "rki_sim_bridge.launcher", str(LAUNCH),
                           "--set", f"recorder.output={bag_dir}", "--set", f"mobile_demo.summary_file={summary}"],
                          cwd=REPO, capture_output=True, text=True, timeout=300)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert "node 'mobile_demo' finished (exit code 0)" in out
    s = json.loads(summary.read_text())
    assert s["reached"] and s["collisions"] == 0, s
    assert s["route"] == ["Room23", "Corridor22", "Elevator2", "Corridor1", "Room12"]
    assert 14.0 < s["distance_m"] < 25.0
    assert s["final_localization_error_m"] < 0.1
    assert s["avoidance_samples"] > 0, "the box on the path was not avoided"
    assert all(n >= 10 for n in s["lines_in_map"].values()) and set(s["lines_in_map"]) == {"1", "2"}
    bag = Bag(bag_dir)
    for topic in ("/scan", "/ground_truth", "/pose", "/line_map", "/goal_path", "/navigation_status", "/world_map",
                  "/floor", "/cmd_vel"):
        assert topic in bag.topics and bag.topics[topic].message_count > 0, topic
    plot = subprocess.run([sys.executable, "-m", "rki_sim_bridge.bag_plot", str(bag_dir), "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=120)
    assert plot.returncode == 0, plot.stderr
    png = tmp_path / "mobile_summary.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and "floors [2, 1]" in plot.stdout
