"""Workspace test: this process talks rki_msgs to a node running in another process."""
from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

import pytest
from rclpy.node import Node
from rki_msgs.msg import TopoEdge, TopoGraph
from rki_msgs.srv import PlanRoute

pytestmark = pytest.mark.ros

TRANSIENT = None


@pytest.fixture
def topology_process(ros_domain):
    exe = Path(os.environ["VIRTUAL_ENV"]) / "lib" / "rki_mobile" / "topology_node"
    proc = subprocess.Popen([str(exe), "--ros-args", "-r", "__node:=topology_remote"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    yield proc
    proc.send_signal(2)
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def test_topo_graph_and_route_service_across_processes(topology_process, rclpy_context, spin_until):
    """A TopoGraph published in another process arrives here, and plan_route answers from there."""
    from rki_mobile.nodes.topology_node import GRAPH_QOS

    probe = Node("probe", context=rclpy_context)
    got: list[TopoGraph] = []
    probe.create_subscription(TopoGraph, "topo_graph", got.append, GRAPH_QOS)
    client = probe.create_client(PlanRoute, "plan_route")
    t0 = time.monotonic()
    assert spin_until([probe], lambda: bool(got) and client.service_is_ready(), 20.0), \
        "no graph / service from the other process"
    latency = time.monotonic() - t0
    elevator_edges = [e for e in got[0].edges if e.type == TopoEdge.TYPE_ELEVATOR]
    assert len(got[0].nodes) == 24 and len(elevator_edges) == 2
    future = client.call_async(PlanRoute.Request(start="Room23", goal="Room12", method="dfs"))
    assert spin_until([probe], future.done, 10.0)
    res = future.result()
    assert res.error_code == PlanRoute.Response.ERROR_NONE, res.error_message
    assert res.route[0] == "Room23" and res.route[-1] == "Room12"
    assert topology_process.poll() is None, "the remote node died"
    probe.destroy_node()
    print(f"graph and service discovered across processes after {latency:.2f} s")


def test_shipped_topology_is_generated_from_the_world_file():
    """rki_mobile's lecture_building_topology.yaml equals what the world file gives today."""
    import subprocess
    import sys
    root = Path(__file__).resolve().parents[1]
    world = root / "src" / "rki_sim_bridge" / "rki_sim_bridge" / "worlds" / "lecture_building.yaml"
    shipped = root / "src" / "rki_mobile" / "rki_mobile" / "data" / "lecture_building_topology.yaml"
    out = subprocess.run([sys.executable, "-m", "rki_mobile.core.topology", str(world)], capture_output=True,
                         text=True, check=True).stdout
    assert out == shipped.read_text(), ("regenerate: python -m rki_mobile.core.topology "
                                        "src/rki_sim_bridge/rki_sim_bridge/worlds/lecture_building.yaml > "
                                        "src/rki_mobile/rki_mobile/data/lecture_building_topology.yaml")
