"""Shared pytest fixtures of the rki workspace.

Every test that uses DDS runs with discovery limited to localhost and a ROS
domain id of its own, so parallel runs on one machine never see each other.
"""
from __future__ import annotations

import itertools
import os
import sys
import time
from pathlib import Path
from typing import Callable, Iterator

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
sys.path.insert(0, str(Path(__file__).resolve().parent / "tests"))  # the replay helpers (tests/replay.py)
_domains = itertools.count()


def fresh_domain_id() -> int:
    """Return a ROS domain id in [1, 100] that differs between tests and processes."""
    return 1 + (os.getpid() * 13 + next(_domains) * 7) % 100


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """Give the test (and the processes it starts) a domain id of its own."""
    domain = fresh_domain_id()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return domain


@pytest.fixture
def rclpy_context(ros_domain: int) -> Iterator[object]:
    """Initialise rclpy in this process on the test's own domain; shut it down after."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


@pytest.fixture
def spin_until(rclpy_context) -> Callable:
    """Return ``spin_until(nodes, predicate, timeout)``: spin the nodes until predicate() or timeout [s].

    One EventsExecutor serves the whole test; nodes are added on first use.
    """
    from rclpy.experimental import EventsExecutor

    executor = EventsExecutor(context=rclpy_context)
    added: list = []

    def run(nodes, predicate: Callable[[], bool], timeout: float = 5.0) -> bool:
        for n in nodes:
            if not any(n is a for a in added):
                executor.add_node(n)
                added.append(n)
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            if predicate():
                return True
            executor.spin_once(timeout_sec=0.02)
        return predicate()

    yield run
    for n in added:
        executor.remove_node(n)
    executor.shutdown()


@pytest.fixture
def launched(ros_domain, tmp_path) -> Iterator[Callable]:
    """Return ``start(launch_yaml_text_or_path)``: run rki_launch on it in its own process for the test.

    The set is stopped with SIGINT at the end of the test and its output printed (shown on failure).
    A node whose executable is not on PATH fails the test at once, naming it (run the tests with
    ./test.sh, which puts the workspace's executables on PATH), instead of a timeout later.
    """
    import subprocess

    from rki_sim_bridge.launcher import LaunchError, find_executable, load_launch_file

    procs = []

    def start(launch) -> "subprocess.Popen":
        path = Path(launch) if isinstance(launch, Path) else tmp_path / f"set{len(procs)}.yaml"
        if not isinstance(launch, Path):
            path.write_text(launch)
        try:
            specs = load_launch_file(path)
        except LaunchError:
            specs = []   # a malformed file is the launcher's to report
        missing = sorted({s.executable for s in specs if find_executable(s.executable) is None})
        if missing:
            pytest.fail(f"executables not found: {', '.join(missing)} (run the tests with ./test.sh, or "
                        "source scripts/env.sh first)")
        proc = subprocess.Popen([sys.executable, "-m", "rki_sim_bridge.launcher", str(path)],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        procs.append(proc)
        return proc

    yield start
    for proc in procs:
        proc.send_signal(2)
        try:
            out, _ = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
        print(out)
