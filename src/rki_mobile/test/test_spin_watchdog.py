"""run_node's stop watchdog: a node whose stop hangs ends by itself, with every thread's stack in the log."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.ros

SCRIPT = r"""
import sys, time
from rclpy.node import Node
from rki_mobile.spin import run_node

class Stuck(Node):
    def __init__(self):
        super().__init__("stuck")
        self.create_timer(0.05, lambda: None)
        print("spinning", flush=True)

    def destroy_node(self):
        if sys.argv[1] == "hang":
            time.sleep(60.0)   # stands in for a teardown that never returns
        super().destroy_node()

sys.exit(run_node(Stuck, []))
"""


def _stop(mode: str) -> tuple[int, float, str]:
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, mode], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    assert proc.stdout.readline().strip() == "spinning"
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    return proc.returncode, time.monotonic() - t0, out


def test_clean_stop_is_quick_and_exits_0(ros_domain):
    rc, dt, out = _stop("clean")
    assert rc == 0, out
    assert dt < 3.0, dt
    assert "Thread" not in out, out


def test_hung_stop_is_ended_by_the_watchdog_with_the_stacks(ros_domain):
    rc, dt, out = _stop("hang")
    assert rc == 1, out
    assert 2.5 < dt < 10.0, dt
    assert "destroy_node" in out and "Timeout" in out, out
