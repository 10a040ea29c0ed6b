"""Workspace tests: nodes in separate processes, started by rki_launch, exchanging rki_msgs."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "src" / "rki_sim_bridge" / "launch"
LECTURE_ROUTE = "Room23 -> Corridor22 -> Elevator2 -> Corridor1 -> Room12"

pytestmark = pytest.mark.ros


def rki_launch(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rki_sim_bridge.launcher", *args], capture_output=True,
                          text=True, timeout=timeout, env=os.environ.copy())


class Running:
    """An rki_launch process whose output is collected line by line."""

    def __init__(self, *args: str) -> None:
        self.proc = subprocess.Popen([sys.executable, "-m", "rki_sim_bridge.launcher", *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.lines: list[str] = []
        os.set_blocking(self.proc.stdout.fileno(), False)

    def read(self) -> str:
        while True:
            line = self.proc.stdout.readline()
            if not line:
                break
            self.lines.append(line)
        return "".join(self.lines)

    def wait_for(self, pattern: str, timeout: float = 20.0) -> re.Match:
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            m = re.search(pattern, self.read())
            if m:
                return m
            time.sleep(0.05)
        raise AssertionError(f"no {pattern!r} within {timeout} s in:\n{self.read()}")

    def finish(self, timeout: float = 20.0) -> int:
        rc = self.proc.wait(timeout=timeout)
        time.sleep(0.05)
        self.read()
        return rc


def write_launch(tmp_path: Path, body: str) -> str:
    file = tmp_path / "set.yaml"
    file.write_text(body)
    return str(file)


TWO_TOPOLOGIES = """
nodes:
  - {name: topo_a, package: rki_mobile, executable: topology_node}
  - {name: topo_b, package: rki_mobile, executable: topology_node, namespace: other}
"""


def test_route_demo_exchanges_graph_and_route_across_processes(ros_domain):
    """The demo's client (own process) receives the TopoGraph and gets the lecture route from the service."""
    out = rki_launch(str(LAUNCH / "route_demo.yaml"))
    assert out.returncode == 0, out.stdout + out.stderr
    assert re.search(r"\[route_client\] .*received topological map: 24 nodes", out.stdout), out.stdout
    assert f"[route_client]" in out.stdout and LECTURE_ROUTE in out.stdout
    assert "node 'route_client' finished (exit code 0)" in out.stdout


def test_route_demo_in_one_process(ros_domain):
    """--single-process runs the same set on one EventsExecutor with the same outcome."""
    out = rki_launch(str(LAUNCH / "route_demo.yaml"), "--single-process")
    assert out.returncode == 0, out.stdout + out.stderr
    assert LECTURE_ROUTE in out.stdout + out.stderr
    assert "in-process" in out.stdout


def test_parameter_override_reaches_the_node(ros_domain):
    """--set route_client.goal=... changes what the client asks for (an unknown goal fails the set)."""
    out = rki_launch(str(LAUNCH / "route_demo.yaml"), "--set", "route_client.goal=Room99")
    assert out.returncode == 1
    assert "unknown room or object 'Room99'" in out.stdout and "node 'route_client' exited with code 1" in out.stdout


def test_killed_node_stops_the_set_with_nonzero_exit(ros_domain, tmp_path):
    """SIGKILL of one node stops the others; rki_launch exits 1 and names the node."""
    run = Running(write_launch(tmp_path, TWO_TOPOLOGIES))
    pid = int(run.wait_for(r"started 'topo_b' \(topology_node, pid (\d+)\)").group(1))
    run.wait_for(r"\[topo_b\] .*serving 'plan_route'")
    run.wait_for(r"\[topo_a\] .*serving 'plan_route'")
    os.kill(pid, signal.SIGKILL)
    rc = run.finish()
    text = run.read()
    assert rc == 1, text
    assert "node 'topo_b' was killed by SIGKILL; stopping the others" in text


def test_sigint_stops_every_node_cleanly(ros_domain, tmp_path):
    """SIGINT to rki_launch stops all nodes and exits 0 without forcing any."""
    run = Running(write_launch(tmp_path, TWO_TOPOLOGIES))
    pids = [int(m) for m in re.findall(r"pid (\d+)", run.wait_for(r"(?s)pid \d+.*pid \d+").group(0))]
    run.wait_for(r"\[topo_b\] .*serving")
    run.wait_for(r"\[topo_a\] .*serving")
    run.proc.send_signal(signal.SIGINT)
    assert run.finish() == 0, run.read()
    assert "did not stop" not in run.read()
    for pid in pids:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


def test_node_failing_at_start_up_fails_the_set(ros_domain, tmp_path):
    """A node whose graph_file is missing exits non-zero; the set stops with 1 naming it."""
    launch = write_launch(tmp_path, """
nodes:
  - {name: good, executable: topology_node}
  - {name: broken, executable: topology_node, parameters: {graph_file: /nonexistent/building.yaml}}
""")
    out = rki_launch(launch)
    assert out.returncode == 1, out.stdout
    assert "/nonexistent/building.yaml" in out.stdout
    assert "node 'broken' exited with code 2" in out.stdout


@pytest.mark.parametrize("body, message", [
    ("nodes: []", "non-empty list 'nodes'"),
    ("nodes:\n  - {name: a}", r"nodes\[0\]: 'executable' must be a non-empty string"),
    ("nodes:\n  - {name: a, executable: topology_node, colour: red}", r"nodes\[0\]: unknown key"),
    ("nodes:\n  - {name: a, executable: topology_node}\n  - {name: a, executable: topology_node}", "duplicate"),
    ("nodes:\n  - {name: a, executable: no_such_node}", "executable 'no_such_node' not found"),
    ("nodes:\n  - {name: a, executable: topology_node, stop_timeout: -1}", r"\(a\): 'stop_timeout' must be"),
    ("nodes:\n  - {name: a, executable: topology_node, stop_timeout: .nan}", r"\(a\): 'stop_timeout' must be"),
])
def test_malformed_launch_file_exits_2_naming_the_entry(ros_domain, tmp_path, body, message):
    """A broken launch file is refused with exit code 2 and a message naming file and entry."""
    out = rki_launch(write_launch(tmp_path, body))
    assert out.returncode == 2
    assert re.search(message, out.stderr), out.stderr


def test_nodes_do_not_outlive_a_killed_launcher(ros_domain, tmp_path):
    """SIGKILL of rki_launch itself takes its nodes down too (parent-death signal)."""
    run = Running(write_launch(tmp_path, TWO_TOPOLOGIES))
    pids = [int(m) for m in re.findall(r"pid (\d+)", run.wait_for(r"(?s)pid \d+.*pid \d+").group(0))]
    run.wait_for(r"\[topo_b\] .*serving")
    run.proc.kill()
    run.proc.wait(timeout=10)
    deadline = time.monotonic() + 10.0
    alive = pids
    while alive and time.monotonic() < deadline:
        alive = [p for p in pids if _alive(p)]
        time.sleep(0.1)
    assert not alive, f"nodes {alive} survived the launcher"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return open(f"/proc/{pid}/stat").read().split()[2] != "Z"
