"""rki_launch: start a set of nodes from a YAML description (ros2 launch stands in).

A launch file lists nodes with their executable, name, namespace, parameters
and remappings::

    nodes:
      - name: topology              # node name, unique in the file (required)
        executable: topology_node   # console entry point (required)
        package: rki_mobile         # package of the executable (required for --single-process)
        namespace: ""               # optional
        parameters: {default_method: shortest}   # optional, plain values
        param_files: [my.yaml]      # optional, relative to the launch file
        remappings: {topo_graph: graph}          # optional, from: to
        env: {RCUTILS_LOGGING_SEVERITY: DEBUG}   # optional, extra environment
        stop_timeout: 35            # optional, this node's wait after SIGINT if longer than --stop-timeout [s]

By default every node runs in its own process; its output lines are prefixed
with its name. Ctrl-C (SIGINT) or SIGTERM stops all of them. When one node
exits, the others are stopped too; the set exits non-zero, naming the node,
if that node failed (non-zero code or killed by a signal), and with 0 if it
ended normally (a one-shot client that did its job). A node still running
``--stop-timeout`` seconds (or its own longer ``stop_timeout``, e.g. the
recorder closing a large bag) after SIGINT is sent SIGUSR1 (an rki node then
prints every thread's stack), then SIGTERM, and 2 s later SIGKILL; the set
then exits 1, as it does when a node exits non-zero while stopping. ``--single-process``
runs the whole set in this process on the EventsExecutor instead.
"""
from __future__ import annotations

import argparse
import importlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml


class LaunchError(ValueError):
    """A launch file is missing or malformed; the message names the file and entry."""


@dataclass(frozen=True)
class NodeSpec:
    """One node of a launch file."""

    name: str
    executable: str
    package: str = ""
    namespace: str = ""
    parameters: dict[str, Any] = field(default_factory=dict)
    param_files: tuple[str, ...] = ()
    remappings: dict[str, str] = field(default_factory=dict)
    env: dict[str, str] = field(default_factory=dict)
    stop_timeout: float = 0.0   # own wait after SIGINT [s]; the launcher waits max(this, --stop-timeout)

    def ros_args(self, params_file: str | None) -> list[str]:
        """Return the ``--ros-args`` part of the command line for this node."""
        args = ["--ros-args", "-r", f"__node:={self.name}"]
        if self.namespace:
            args += ["-r", f"__ns:={'/' + self.namespace.strip('/')}"]
        for f in self.param_files:
            args += ["--params-file", f]
        if params_file:
            args += ["--params-file", params_file]
        for src, dst in self.remappings.items():
            args += ["-r", f"{src}:={dst}"]
        return args


_KEYS = {"name", "executable", "package", "namespace", "parameters", "param_files", "remappings", "env",
         "stop_timeout"}


def load_launch_file(path: str | Path, overrides: dict[str, dict[str, Any]] | None = None) -> list[NodeSpec]:
    """Read and check a launch file; ``overrides`` maps node name -> extra parameters.

    Raises:
        LaunchError: The file is missing, not YAML, or an entry is wrong (named).
    """
    path = Path(path)
    if not path.is_file():
        raise LaunchError(f"launch file '{path}' does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise LaunchError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(data, dict) or not isinstance(data.get("nodes"), list) or not data["nodes"]:
        raise LaunchError(f"{path}: expected a mapping with a non-empty list 'nodes'")
    specs: list[NodeSpec] = []
    for i, entry in enumerate(data["nodes"]):
        where = f"{path}: nodes[{i}]"
        if not isinstance(entry, dict):
            raise LaunchError(f"{where}: expected a mapping")
        unknown = set(entry) - _KEYS
        if unknown:
            raise LaunchError(f"{where}: unknown key(s) {sorted(unknown)}; valid: {sorted(_KEYS)}")
        for key in ("name", "executable"):
            if not isinstance(entry.get(key), str) or not entry[key]:
                raise LaunchError(f"{where}: '{key}' must be a non-empty string")
        for key in ("parameters", "remappings", "env"):
            if not isinstance(entry.get(key, {}), dict):
                raise LaunchError(f"{where} ({entry['name']}): '{key}' must be a mapping")
        files = entry.get("param_files", [])
        if not isinstance(files, list):
            raise LaunchError(f"{where} ({entry['name']}): 'param_files' must be a list")
        resolved = []
        for f in files:
            fp = (path.parent / f) if not Path(f).is_absolute() else Path(f)
            if not fp.is_file():
                raise LaunchError(f"{where} ({entry['name']}): parameter file '{fp}' does not exist")
            resolved.append(str(fp))
        stop_timeout = entry.get("stop_timeout", 0.0)
        if (isinstance(stop_timeout, bool) or not isinstance(stop_timeout, (int, float))
                or not 0 <= stop_timeout < 3600):
            raise LaunchError(f"{where} ({entry['name']}): 'stop_timeout' must be a number of seconds in [0, 3600)")
        params = dict(entry.get("parameters", {}))
        params.update((overrides or {}).get(entry["name"], {}))
        specs.append(NodeSpec(entry["name"], entry["executable"], str(entry.get("package", "")),
                              str(entry.get("namespace", "")), params, tuple(resolved),
                              {str(k): str(v) for k, v in entry.get("remappings", {}).items()},
                              {str(k): str(v) for k, v in entry.get("env", {}).items()}, float(stop_timeout)))
    names = [s.name for s in specs]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise LaunchError(f"{path}: duplicate node name(s) {dupes}")
    return specs


def _write_params(spec: NodeSpec, folder: str) -> str | None:
    if not spec.parameters:
        return None
    file = Path(folder) / f"{spec.name}.params.yaml"
    file.write_text(yaml.safe_dump({"/**": {"ros__parameters": spec.parameters}}))
    return str(file)


def find_executable(name: str) -> str | None:
    """Path of a node executable: on PATH, else next to this interpreter (the venv's bin); None if neither."""
    return shutil.which(name) or shutil.which(name, path=str(Path(sys.executable).parent))


def _describe_exit(code: int) -> str:
    if code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with code {code}"


class ProcessSet:
    """The nodes of a launch file, each in its own process."""

    def __init__(self, specs: list[NodeSpec], stop_timeout: float = 5.0) -> None:
        self.specs = specs
        self.stop_timeout = stop_timeout
        self.procs: dict[str, subprocess.Popen] = {}
        self._threads: list[threading.Thread] = []
        self._print_lock = threading.Lock()
        self._stop_requested = False
        self._tmp = tempfile.TemporaryDirectory(prefix="rki_launch_")

    def log(self, text: str) -> None:
        """Print a launcher line."""
        with self._print_lock:
            print(f"[launch] {text}", flush=True)

    def _pump(self, name: str, stream) -> None:
        for raw in iter(stream.readline, b""):
            with self._print_lock:
                sys.stdout.write(f"[{name}] {raw.decode(errors='replace').rstrip()}\n")
                sys.stdout.flush()
        stream.close()

    def start(self) -> None:
        """Start every node; raise LaunchError if an executable cannot be found."""
        exes = {spec.name: find_executable(spec.executable) for spec in self.specs}
        for spec in self.specs:
            if exes[spec.name] is None:
                raise LaunchError(f"node '{spec.name}': executable '{spec.executable}' not found on PATH "
                                  f"(is the workspace set up? run ./run.sh or scripts/setup.sh)")
        for spec in self.specs:
            exe = exes[spec.name]
            env = dict(os.environ, PYTHONUNBUFFERED="1", RCUTILS_COLORIZED_OUTPUT="0", **spec.env)
            cmd = [exe, *spec.ros_args(_write_params(spec, self._tmp.name))]
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                                    start_new_session=True, preexec_fn=_die_with_parent)
            self.procs[spec.name] = proc
            t = threading.Thread(target=self._pump, args=(spec.name, proc.stdout), daemon=True)
            t.start()
            self._threads.append(t)
            self.log(f"started '{spec.name}' ({spec.executable}, pid {proc.pid})")

    def request_stop(self, *_args) -> None:
        """Ask the set to stop (signal handler)."""
        self._stop_requested = True

    def wait(self, duration: float | None = None) -> int:
        """Supervise until a node exits, a stop is requested or ``duration`` [s] passed; return the exit code."""
        t_end = None if duration is None else time.monotonic() + duration
        code = 0
        while True:
            if self._stop_requested:
                self.log("stop requested")
                break
            if t_end is not None and time.monotonic() >= t_end:
                self.log(f"duration of {duration:g} s reached")
                break
            ended = [(n, p.returncode) for n, p in self.procs.items() if p.poll() is not None]
            if ended:
                name, rc = ended[0]
                if rc == 0:
                    self.log(f"node '{name}' finished (exit code 0); stopping the others")
                else:
                    self.log(f"node '{name}' {_describe_exit(rc)}; stopping the others")
                    code = 1
                break
            time.sleep(0.05)
        return max(code, self.stop())

    def stop(self) -> int:
        """Stop every running node: SIGINT, then SIGTERM, then SIGKILL.

        Each node gets ``max(--stop-timeout, its stop_timeout)`` after SIGINT, then
        SIGUSR1 (rki nodes print their threads' stacks) and SIGTERM, and 2 s later
        SIGKILL. Returns 1 if a node had to be forced or exited non-zero while stopping.
        """
        failed = 0
        specs = {s.name: s for s in self.specs}
        running = {n: p for n, p in self.procs.items() if p.poll() is None}
        for p in running.values():
            _signal(p, signal.SIGINT)
        t0 = time.monotonic()
        deadline = {n: t0 + max(self.stop_timeout, specs[n].stop_timeout) for n in running}
        termed: dict[str, float] = {}   # name -> when SIGTERM was sent
        killed: set[str] = set()
        while True:
            alive = [n for n, p in running.items() if p.poll() is None]
            if not alive:
                break
            now = time.monotonic()
            late = [n for n in alive if n not in termed and now >= deadline[n]]
            for n in late:
                self.log(f"node '{n}' did not stop after SIGINT; sending SIGTERM")
                _signal(running[n], signal.SIGUSR1)
            if late:
                time.sleep(0.2)       # the stacks are printed before SIGTERM ends the node
                for n in late:
                    _signal(running[n], signal.SIGTERM)
                    termed[n] = time.monotonic()
                failed = 1
            for n in alive:
                if n in termed and n not in killed and now - termed[n] >= 2.0:
                    self.log(f"node '{n}' did not stop after SIGTERM; sending SIGKILL")
                    _signal(running[n], signal.SIGKILL)
                    killed.add(n)
            time.sleep(0.02)
        for name, p in running.items():
            rc = p.wait()
            if rc not in (0, -signal.SIGINT, -signal.SIGTERM, -signal.SIGKILL):
                self.log(f"node '{name}' {_describe_exit(rc)} while stopping")
                failed = 1
        for t in self._threads:
            t.join(timeout=1.0)
        self._tmp.cleanup()
        return failed


def _die_with_parent() -> None:
    """In the child before exec: get SIGTERM if the launcher dies (Linux), so no node outlives it."""
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _signal(proc: subprocess.Popen, sig: int) -> None:
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass


def run_single_process(specs: list[NodeSpec], duration: float | None = None) -> int:
    """Run every node in this process on one EventsExecutor; return the exit code.

    Each node module must define ``NODE_CLASS``; the entry point named by
    ``executable`` tells which module that is.
    """
    from importlib.metadata import entry_points

    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    scripts = {ep.name: ep for ep in entry_points(group="console_scripts")}
    classes = []
    for spec in specs:
        ep = scripts.get(spec.executable)
        if ep is None:
            raise LaunchError(f"node '{spec.name}': no console entry point '{spec.executable}'")
        module = importlib.import_module(ep.value.split(":")[0])
        if not hasattr(module, "NODE_CLASS"):
            raise LaunchError(f"node '{spec.name}': module {module.__name__} has no NODE_CLASS, "
                              f"so it cannot run in a shared process")
        classes.append(module.NODE_CLASS)
    tmp = tempfile.TemporaryDirectory(prefix="rki_launch_")
    rclpy.init(args=[])
    executor = EventsExecutor()
    nodes = []
    code = 0
    try:
        for spec, cls in zip(specs, classes):
            node = cls(cli_args=spec.ros_args(_write_params(spec, tmp.name)), use_global_arguments=False)
            nodes.append((spec.name, node))
            executor.add_node(node)
            print(f"[launch] started '{spec.name}' ({spec.executable}, in-process)", flush=True)
        t_end = None if duration is None else time.monotonic() + duration
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
            done = [(n, node.exit_code) for n, node in nodes if getattr(node, "exit_code", None) is not None]
            if done:
                name, rc = done[0]
                print(f"[launch] node '{name}' finished with exit code {rc}; stopping the others", flush=True)
                code = 0 if rc == 0 else 1
                break
            if t_end is not None and time.monotonic() >= t_end:
                print(f"[launch] duration of {duration:g} s reached", flush=True)
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        print("[launch] stop requested", flush=True)
    except ValueError as exc:
        print(f"[launch] a node failed to start: {exc}", file=sys.stderr, flush=True)
        code = 1
    finally:
        for _, node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
        tmp.cleanup()
    return code


def _parse_set(values: list[str]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for v in values:
        key, sep, raw = v.partition("=")
        node, dot, param = key.partition(".")
        if not sep or not dot or not node or not param:
            raise LaunchError(f"--set '{v}': expected NODE.PARAM=VALUE")
        out.setdefault(node, {})[param] = yaml.safe_load(raw)
    return out


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``rki_launch``."""
    parser = argparse.ArgumentParser(prog="rki_launch", description=__doc__.split("\n\n")[0])
    parser.add_argument("launch_file", help="YAML launch file")
    parser.add_argument("--single-process", action="store_true",
                        help="run all nodes in this process on the EventsExecutor")
    parser.add_argument("--duration", type=float, default=None,
                        help="stop the set after this many seconds (exit 0)")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                        help="override a parameter of one node (YAML value)")
    parser.add_argument("--stop-timeout", type=float, default=5.0,
                        help="seconds to wait after SIGINT before SIGTERM [s]")
    args = parser.parse_args(argv)
    try:
        specs = load_launch_file(args.launch_file, _parse_set(args.set))
        if args.single_process:
            return run_single_process(specs, args.duration)
        procs = ProcessSet(specs, args.stop_timeout)
        signal.signal(signal.SIGINT, procs.request_stop)
        signal.signal(signal.SIGTERM, procs.request_stop)
        try:
            procs.start()
        except LaunchError:
            procs.stop()
            raise
        return procs.wait(args.duration)
    except LaunchError as exc:
        print(f"[launch] error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
