"""Record the golden bags of bags/ (the regression inputs and accepted outputs).

Usage (from the repository root, after set-up)::

    python -m rki_sim_bridge.golden mobile_tour [--out bags]
    python -m rki_sim_bridge.golden arm [--out bags]
    python -m rki_sim_bridge.golden coverage [--out bags]

Each recording starts a node set with rki_launch: the simulator, the nodes
whose outputs are the regression reference, the bag recorder (simulated
receive times, zstd compression) and, for the mobile tour, a scripted driver
whose exit ends the set (for the coverage run: the coverage demo's supervisor). An existing bag of the same name is replaced. Re-record
only when a change of the outputs is intended, and say so in the commit.
"""
from __future__ import annotations

import argparse
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[3]
WORLD = Path(__file__).resolve().parent / "worlds" / "lecture_building.yaml"

#: Room23 -> its door -> Corridor22 west -> back east -> through its door into Room25.
TOUR = [10.5, 4.6, 10.5, 7.2, 4.0, 7.2, 13.5, 7.2, 13.5, 4.0, 15.0, 3.0]
MOBILE_TOPICS = ["/joint_states", "/imu", "/landmarks", "/floor", "/scan", "/ground_truth", "/odom", "/pose",
                 "/world_map", "/scan_lines", "/line_map", "/line_topology"]
COVERAGE_TOPICS = ["/world_map", "/floor", "/pose", "/scan", "/ground_truth", "/cmd_vel", "/coverage_path",
                   "/coverage_progress"]
#: The storeroom of the coverage world with a box that is not on its map (also used by the coverage demo test).
COVERAGE_START = [11.0, 1.2, 1.5707963267948966]
COVERAGE_BOX = [0.0, 12.55, 5.55, 12.95, 5.95]
RECORDER_STOP_S = 35.0   # the recorder's stop_timeout: closing the bag may take longer than the launcher's default
ARM_TOPICS = ["/joint_states", "/joint_trajectory", "/current_command", "/axis_control_state"]


def mobile_tour_set(out: Path) -> dict:
    """Simulator (4x real time), odometry, fusion, line map, tour driver and recorder."""
    return {"nodes": [
        {"name": "mobile_sim", "executable": "mobile_sim_node", "parameters": {"speed_factor": 4.0, "seed": 11, "start_delay": 4.0}},
        {"name": "odometry", "executable": "odometry_node", "parameters": {"use_sim_time": True}},
        {"name": "fusion", "executable": "fusion_node",
         "parameters": {"use_sim_time": True, "landmark_file": str(WORLD), "initial_pose": [9.0, 3.0, 1.5707963267948966],
                        "initial_floor": 2}},
        {"name": "line_map", "executable": "line_map_node", "parameters": {"use_sim_time": True}},
        {"name": "recorder", "executable": "bag_recorder_node", "stop_timeout": RECORDER_STOP_S,
         "parameters": {"output": str(out), "topics": MOBILE_TOPICS, "use_sim_time": True, "compression": "zstd"}},
        {"name": "tour_driver", "executable": "tour_driver_node",
         "parameters": {"waypoints": TOUR, "speed": 0.4, "use_sim_time": True}},
    ]}


def arm_set(out: Path) -> dict:
    """Arm simulator (lockstep), trajectory with the lecture path, axis control with feedforward, recorder."""
    q0 = [0.0, 0.3490658503988659, 0.17453292519943295, 0.0, 1.0471975511965976, 0.0]
    return {"nodes": [
        {"name": "recorder", "executable": "bag_recorder_node", "stop_timeout": RECORDER_STOP_S,
         "parameters": {"output": str(out), "topics": ARM_TOPICS, "use_sim_time": True, "compression": "zstd",
                        "queue_depth": 0}},
        {"name": "arm_sim", "executable": "arm_sim_node", "parameters": {"robot": "kr160", "q0": q0, "sim.seed": 3}},
        {"name": "trajectory", "executable": "trajectory_node",
         "parameters": {"robot": "kr160", "start_path": "lecture_test", "move_duration": 2.0}},
        {"name": "axis_control", "executable": "axis_control_node",
         "parameters": {"robot": "kr160", "structure": "axis_feedforward"}},
    ]}


def coverage_set(out: Path) -> dict:
    """The coverage demo's set (src/rki_sim_bridge/launch/coverage_demo.yaml) on the storeroom, recording less."""
    spec = yaml.safe_load((ROOT / "src" / "rki_sim_bridge" / "launch" / "coverage_demo.yaml").read_text())
    nodes = {n["name"]: n for n in spec["nodes"]}
    nodes["mobile_sim"]["parameters"].update(start_pose=COVERAGE_START, extra_obstacles=COVERAGE_BOX,
                                             start_delay=4.0, seed=5)
    nodes["fusion"]["parameters"].update(initial_pose=COVERAGE_START,
                                         landmark_file=str(ROOT / nodes["fusion"]["parameters"]["landmark_file"]))
    nodes["coverage_demo"]["parameters"].update(region="Storeroom", summary_file="")
    nodes["recorder"]["parameters"] = {"output": str(out), "topics": COVERAGE_TOPICS, "use_sim_time": True,
                                       "compression": "zstd"}
    return spec


def record(name: str, out_dir: Path) -> int:
    """Record one golden bag; return the launcher's exit code."""
    out = out_dir / name
    readme = (out / "README.md").read_text() if (out / "README.md").exists() else None
    if out.exists():
        shutil.rmtree(out)
    spec = {"mobile_tour": mobile_tour_set, "arm": arm_set, "coverage": coverage_set}[name](out)
    args = ["--duration", "25"] if name == "arm" else []
    with tempfile.TemporaryDirectory() as tmp:
        launch = Path(tmp) / f"{name}.yaml"
        launch.write_text(yaml.safe_dump(spec))
        proc = subprocess.Popen([sys.executable, "-m", "rki_sim_bridge.launcher", str(launch), *args])
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the launcher's to handle
        try:
            return proc.wait()
        finally:
            signal.signal(signal.SIGINT, previous)
            if readme is not None:   # the bag's README stays (update its figures by hand), even if recording failed
                out.mkdir(parents=True, exist_ok=True)
                (out / "README.md").write_text(readme)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("name", choices=["mobile_tour", "arm", "coverage"])
    parser.add_argument("--out", default=str(ROOT / "bags"))
    args = parser.parse_args()
    return record(args.name, Path(args.out))


if __name__ == "__main__":
    raise SystemExit(main())
