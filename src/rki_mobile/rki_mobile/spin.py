"""Start-up and spinning of one node (shared by every ``*_node`` entry point).

rki_manipulator carries a copy so that it does not depend on rki_mobile;
rki_sim_bridge (which depends on both) uses this one. Keep the two alike.
"""
from __future__ import annotations

import signal
import sys
from typing import Callable

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node, spin it on the EventsExecutor until shutdown, clean up.

    SIGINT and SIGTERM only set a flag that the loop of ``spin_once`` checks
    (``EventsExecutor.spin`` would not return on them), so a callback is never
    cut short: the node stops between callbacks and shuts down cleanly. A node that sets an integer
    attribute ``exit_code`` ends the loop and that code is returned (a
    one-shot client, for example). A configuration error raised by the node's
    constructor is logged and returns 2.

    Returns:
        The process exit code.
    """
    rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(True))
    node = None
    executor = EventsExecutor()
    code = 0
    try:
        node = factory()
        executor.add_node(node)
        while rclpy.ok() and not stop and getattr(node, "exit_code", None) is None:
            executor.spin_once(timeout_sec=0.1)
        code = int(getattr(node, "exit_code", None) or 0)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        if rclpy.ok():  # a real failure, not a callback cut short by shutdown
            raise
    except ValueError as exc:  # invalid parameters or files: say so, exit non-zero
        print(f"[FATAL] {exc}", file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
    return code
