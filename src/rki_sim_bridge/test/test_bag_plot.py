"""Tests of rki_bag_plot on the golden bags."""
from __future__ import annotations

from pathlib import Path

from rki_sim_bridge.bag_plot import main

BAGS = Path(__file__).resolve().parents[3] / "bags"


def test_mobile_tour_gives_a_trajectory_png(tmp_path):
    """The mobile tour yields trajectories.png, a valid PNG of the stated size."""
    assert main([str(BAGS / "mobile_tour"), "--out", str(tmp_path)]) == 0
    data = (tmp_path / "trajectories.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and int.from_bytes(data[16:20], "big") == 900


def test_arm_bag_gives_a_deviation_png_and_a_missing_bag_fails(tmp_path, capsys):
    """The arm bag yields tool_deviation.png; a missing bag exits 1 with its name."""
    assert main([str(BAGS / "arm"), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "tool_deviation.png").stat().st_size > 1000
    assert main([str(tmp_path / "nope"), "--out", str(tmp_path)]) == 1
    assert "nope" in capsys.readouterr().err


def test_coverage_bag_gives_a_coverage_png_with_the_final_count(tmp_path, capsys):
    """The coverage bag yields coverage.png and the map summary; the printed count is the recorded final one."""
    assert main([str(BAGS / "coverage"), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "coverage.png" in out and "Storeroom: 95 of 95 cells" in out
    data = (tmp_path / "coverage.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and int.from_bytes(data[16:20], "big") == 900
    assert (tmp_path / "mobile_summary.png").stat().st_size > 1000
