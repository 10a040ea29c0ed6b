"""Start-up and spinning of one node (shared by every ``*_node`` entry point).

rki_manipulator carries a copy so that it does not depend on rki_mobile;
rki_sim_bridge (which depends on both) uses this one. Keep the two alike.
"""
from __future__ import annotations

import faulthandler
import signal
import sys
from typing import Callable

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

#: Longest time [s] one step of the stop (leaving the spin loop, destroying the node, shutting
#: down the executor, shutting down rclpy) may take before the watchdog ends the process.
STOP_GRACE_S = 3.0


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node, spin it on the EventsExecutor until shutdown, clean up.

    SIGINT and SIGTERM only set a flag that the loop of ``spin_once`` checks
    (``EventsExecutor.spin`` would not return on them), so a callback is never
    cut short: the node stops between callbacks and shuts down cleanly. A node that sets an integer
    attribute ``exit_code`` ends the loop and that code is returned (a
    one-shot client, for example). A configuration error raised by the node's
    constructor is logged and returns 2. A stop that hangs is ended by a
    watchdog (see ``_watchdog``; a node attribute ``stop_grace_s`` replaces
    ``STOP_GRACE_S``); SIGUSR1 prints the stacks of every thread. A node with
    a true attribute ``spin_in_batches`` (the bag recorder) is spun with
    ``spin_until_future_complete`` on a future that never completes, 0.1 s per
    call: the executor then runs the callbacks of a burst in C++ without a
    Python loop iteration per event; a stop request or ``exit_code`` is seen
    within 0.1 s either way.

    Returns:
        The process exit code.
    """
    rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    node = None   # before the handlers: a signal during start-up may ask for the grace

    def grace() -> float:   # a node whose stop does real work (closing a bag) may ask for longer
        return float(getattr(node, "stop_grace_s", STOP_GRACE_S))

    def request_stop(*_args) -> None:
        stop.append(True)
        _watchdog(grace())

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, request_stop)
    # `kill -USR1 <pid>` prints every thread's stack (the launcher does so before it escalates).
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    executor = EventsExecutor()
    code = 0
    try:
        node = factory()
        executor.add_node(node)
        if getattr(node, "spin_in_batches", False):
            never = Future()

            def spin() -> None:
                executor.spin_until_future_complete(never, timeout_sec=0.1)
        else:
            def spin() -> None:
                executor.spin_once(timeout_sec=0.1)
        while rclpy.ok() and not stop and getattr(node, "exit_code", None) is None:
            spin()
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
        _watchdog(grace())
        if node is not None:
            node.destroy_node()
        _watchdog(grace())
        executor.shutdown()
        _watchdog(grace())
        rclpy.try_shutdown()
        faulthandler.cancel_dump_traceback_later()
    return code


def _watchdog(seconds: float = STOP_GRACE_S) -> None:
    """(Re)arm the stop watchdog for the next step of the stop.

    If that step takes longer than ``seconds``, faulthandler (from a thread of its own, so
    this works while the main thread hangs in C code) prints every thread's stack to stderr
    and ends the process with exit code 1. A clean stop takes well under a second. A hung
    stop (seen once in CI: mobile_sim at 3x speed ignored SIGINT and SIGTERM until SIGKILL;
    not reproduced since) then ends by itself, and the stacks in the log show where it hung.
    """
    faulthandler.dump_traceback_later(seconds, exit=True)
