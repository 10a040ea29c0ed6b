# Topological map of the lecture building (lecture 2.3, "Topologische
# Weltmodellierung"): a semantic building description that topology_node
# loads when no other graph is given.
#
# nodes: name (unique), kind (room | corridor | elevator | door | place),
#        floor [1], x, y: representative position in the map frame [m].
#        An elevator that serves several floors is one node (the lecture's
#        "Fahrstuhl2"); its floor is the floor of its lowest stop.
# edges: from, to (node names; edges are undirected), type (door | passage |
#        elevator), cost: expected traversal time [s] (an elevator edge holds
#        the waiting and travel time), optional name, via [x, y] where the
#        edge is crossed [m], width [m], open (default true).
# facts: the semantic layer, subject / relation / object, optional pose
#        [x, y, yaw] in the map frame [m, m, rad].
nodes:
  - {name: Room21, kind: room, floor: 2, x: 3.0, y: 7.5}
  - {name: Room22, kind: room, floor: 2, x: 9.0, y: 7.5}
  - {name: Room23, kind: room, floor: 2, x: 15.0, y: 7.5}
  - {name: Room24, kind: room, floor: 2, x: 21.0, y: 2.5}
  - {name: Corridor22, kind: corridor, floor: 2, x: 14.0, y: 5.0}
  - {name: Corridor21, kind: corridor, floor: 2, x: 30.0, y: 5.0}
  - {name: Elevator2, kind: elevator, floor: 1, x: 27.0, y: 1.5}
  - {name: Elevator1, kind: elevator, floor: 1, x: 1.0, y: 1.5}
  - {name: Corridor1, kind: corridor, floor: 1, x: 14.0, y: 5.0}
  - {name: Room11, kind: room, floor: 1, x: 3.0, y: 7.5}
  - {name: Room12, kind: room, floor: 1, x: 9.0, y: 7.5}
  - {name: Room13, kind: room, floor: 1, x: 15.0, y: 7.5}
  - {name: Storage1, kind: room, floor: 1, x: 21.0, y: 2.5}
edges:
  - {from: Room21, to: Corridor22, type: door, cost: 12.0, name: D21, width: 0.9}
  - {from: Room22, to: Corridor22, type: door, cost: 8.0, name: D22, width: 0.9}
  - {from: Room23, to: Corridor22, type: door, cost: 6.0, name: D23, width: 0.9}
  - {from: Room22, to: Room23, type: door, cost: 6.0, name: D22_23, width: 0.8}
  - {from: Room24, to: Corridor22, type: door, cost: 10.0, name: D24, width: 0.9}
  - {from: Corridor22, to: Corridor21, type: passage, cost: 14.0, name: P22_21, width: 2.0}
  - {from: Corridor22, to: Elevator2, type: elevator, cost: 40.0, name: E2_floor2}
  - {from: Elevator2, to: Corridor1, type: elevator, cost: 40.0, name: E2_floor1}
  - {from: Corridor22, to: Elevator1, type: elevator, cost: 45.0, name: E1_floor2}
  - {from: Elevator1, to: Corridor1, type: elevator, cost: 45.0, name: E1_floor1}
  - {from: Room11, to: Corridor1, type: door, cost: 12.0, name: D11, width: 0.9}
  - {from: Room12, to: Corridor1, type: door, cost: 8.0, name: D12, width: 0.9}
  - {from: Room13, to: Corridor1, type: door, cost: 6.0, name: D13, width: 0.9}
  - {from: Storage1, to: Room13, type: door, cost: 6.0, name: D13_S, width: 0.8}
facts:
  - {subject: Room21, relation: connected_to, object: Corridor22}
  - {subject: "Paul's table", relation: in, object: Room22, pose: [9.5, 8.0, 0.0]}
