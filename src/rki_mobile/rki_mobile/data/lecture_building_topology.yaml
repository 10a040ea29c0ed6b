# Topological map of the lecture building (lecture 2.3), generated from the simulator's
# world file by: python -m rki_mobile.core.topology src/rki_sim_bridge/rki_sim_bridge/worlds/lecture_building.yaml
# (a workspace test checks that it is up to date). Format: see rki_mobile/README.md.
nodes:
- {name: Corridor1, kind: corridor, floor: 1, x: 18.0, y: 7.0}
- {name: Room11, kind: room, floor: 1, x: 3.0, y: 3.0}
- {name: Room12, kind: room, floor: 1, x: 9.0, y: 3.0}
- {name: Room13, kind: room, floor: 1, x: 15.0, y: 3.0}
- {name: Lobby1, kind: room, floor: 1, x: 24.0, y: 3.0}
- {name: Room15, kind: room, floor: 1, x: 33.0, y: 3.0}
- {name: Room16, kind: room, floor: 1, x: 3.0, y: 11.0}
- {name: Elevator2, kind: elevator, floor: 1, x: 7.25, y: 9.25}
- {name: Room17, kind: room, floor: 1, x: 11.5, y: 11.0}
- {name: Room18, kind: room, floor: 1, x: 17.5, y: 11.0}
- {name: Room19, kind: room, floor: 1, x: 24.5, y: 11.0}
- {name: Kitchen1, kind: room, floor: 1, x: 32.25, y: 11.0}
- {name: Corridor22, kind: corridor, floor: 2, x: 18.0, y: 7.0}
- {name: Room21, kind: room, floor: 2, x: 3.0, y: 3.0}
- {name: Room23, kind: room, floor: 2, x: 9.0, y: 3.0}
- {name: Room25, kind: room, floor: 2, x: 15.0, y: 3.0}
- {name: Room27, kind: room, floor: 2, x: 21.0, y: 3.0}
- {name: Lab29, kind: room, floor: 2, x: 30.0, y: 3.0}
- {name: Room22, kind: room, floor: 2, x: 3.0, y: 11.0}
- {name: Room24, kind: room, floor: 2, x: 11.5, y: 11.0}
- {name: Corridor24, kind: corridor, floor: 2, x: 15.5, y: 11.0}
- {name: Room26, kind: room, floor: 2, x: 19.5, y: 11.0}
- {name: Room28, kind: room, floor: 2, x: 25.5, y: 11.0}
- {name: Room30, kind: room, floor: 2, x: 32.25, y: 11.0}
edges:
- from: Room11
  to: Corridor1
  type: door
  cost: 33.782
  name: door_Room11_Corridor1
  via: [4.5, 6.0]
  width: 0.9
  open: true
- from: Room12
  to: Corridor1
  type: door
  cost: 21.841
  name: door_Room12_Corridor1
  via: [10.5, 6.0]
  width: 0.9
  open: true
- from: Room13
  to: Corridor1
  type: door
  cost: 10.314
  name: door_Room13_Corridor1
  via: [16.5, 6.0]
  width: 0.9
  open: true
- from: Lobby1
  to: Corridor1
  type: passage
  cost: 14.472
  name: door_Lobby1_Corridor1
  via: [20.0, 6.0]
  width: 1.6
  open: true
- from: Lobby1
  to: Corridor1
  type: passage
  cost: 30.1
  name: door_Lobby1_Corridor1_2
  via: [28.0, 6.0]
  width: 1.6
  open: true
- from: Room15
  to: Corridor1
  type: door
  cost: 33.782
  name: door_Room15_Corridor1
  via: [31.5, 6.0]
  width: 0.9
  open: true
- from: Room16
  to: Corridor1
  type: door
  cost: 33.782
  name: door_Room16_Corridor1
  via: [4.5, 8.0]
  width: 0.9
  open: true
- from: Elevator2
  to: Corridor1
  type: elevator
  cost: 28.093
  name: door_Elevator1_Corridor1
  via: [7.25, 8.0]
  width: 1.1
  open: true
- from: Room17
  to: Corridor1
  type: door
  cost: 22.833
  name: door_Room17_Corridor1
  via: [10.0, 8.0]
  width: 0.9
  open: true
- from: Room18
  to: Corridor1
  type: door
  cost: 8.911
  name: door_Room18_Corridor1
  via: [17.0, 8.0]
  width: 0.9
  open: true
- from: Room19
  to: Corridor1
  type: door
  cost: 18.248
  name: door_Room19_Corridor1
  via: [24.0, 8.0]
  width: 0.9
  open: true
- from: Kitchen1
  to: Corridor1
  type: door
  cost: 32.577
  name: door_Kitchen1_Corridor1
  via: [31.0, 8.0]
  width: 0.9
  open: true
- from: Room11
  to: Room12
  type: door
  cost: 12.0
  name: door_Room11_Room12
  via: [6.0, 3.0]
  width: 0.8
  open: true
- from: Room13
  to: Lobby1
  type: door
  cost: 18.0
  name: door_Room13_Lobby1
  via: [18.0, 3.0]
  width: 0.9
  open: true
- from: Room17
  to: Room18
  type: door
  cost: 12.0
  name: door_Room17_Room18
  via: [14.5, 11.0]
  width: 0.8
  open: true
- from: Room21
  to: Corridor22
  type: door
  cost: 33.782
  name: door_Room21_Corridor22
  via: [4.5, 6.0]
  width: 0.9
  open: true
- from: Room23
  to: Corridor22
  type: door
  cost: 21.841
  name: door_Room23_Corridor22
  via: [10.5, 6.0]
  width: 0.9
  open: true
- from: Room25
  to: Corridor22
  type: door
  cost: 15.928
  name: door_Room25_Corridor22
  via: [13.5, 6.0]
  width: 0.9
  open: true
- from: Room27
  to: Corridor22
  type: door
  cost: 15.928
  name: door_Room27_Corridor22
  via: [22.5, 6.0]
  width: 0.9
  open: true
- from: Lab29
  to: Corridor22
  type: door
  cost: 25.949
  name: door_Lab29_Corridor22
  via: [25.5, 6.0]
  width: 1.2
  open: true
- from: Room22
  to: Corridor22
  type: door
  cost: 33.782
  name: door_Room22_Corridor22
  via: [4.5, 8.0]
  width: 0.9
  open: true
- from: Elevator2
  to: Corridor22
  type: elevator
  cost: 28.093
  name: door_Elevator2_Corridor22
  via: [7.25, 8.0]
  width: 1.1
  open: true
- from: Room24
  to: Corridor22
  type: door
  cost: 22.833
  name: door_Room24_Corridor22
  via: [10.0, 8.0]
  width: 0.9
  open: true
- from: Corridor24
  to: Corridor22
  type: passage
  cost: 11.385
  name: door_Corridor24_Corridor22
  via: [15.5, 8.0]
  width: 2.0
  open: true
- from: Room28
  to: Corridor22
  type: door
  cost: 18.874
  name: door_Room28_Corridor22
  via: [24.0, 8.0]
  width: 0.9
  open: true
- from: Room30
  to: Corridor22
  type: door
  cost: 31.583
  name: door_Room30_Corridor22
  via: [30.0, 8.0]
  width: 0.9
  open: true
- from: Room21
  to: Room23
  type: door
  cost: 12.0
  name: door_Room21_Room23
  via: [6.0, 3.0]
  width: 0.8
  open: true
- from: Room25
  to: Room27
  type: door
  cost: 12.0
  name: door_Room25_Room27
  via: [18.0, 3.0]
  width: 0.8
  open: true
- from: Room24
  to: Corridor24
  type: door
  cost: 8.0
  name: door_Room24_Corridor24
  via: [14.5, 11.0]
  width: 0.9
  open: true
- from: Corridor24
  to: Room26
  type: door
  cost: 9.153
  name: door_Corridor24_Room26
  via: [16.5, 12.0]
  width: 0.85
  open: true
- from: Room28
  to: Room30
  type: door
  cost: 13.5
  name: door_Room28_Room30
  via: [28.5, 11.0]
  width: 0.8
  open: true
facts:
- {subject: Room11, relation: connected_to, object: Corridor1}
- {subject: Room12, relation: connected_to, object: Corridor1}
- {subject: Room13, relation: connected_to, object: Corridor1}
- {subject: Lobby1, relation: connected_to, object: Corridor1}
- {subject: Lobby1, relation: connected_to, object: Corridor1}
- {subject: Room15, relation: connected_to, object: Corridor1}
- {subject: Room16, relation: connected_to, object: Corridor1}
- {subject: Elevator2, relation: connected_to, object: Corridor1}
- {subject: Room17, relation: connected_to, object: Corridor1}
- {subject: Room18, relation: connected_to, object: Corridor1}
- {subject: Room19, relation: connected_to, object: Corridor1}
- {subject: Kitchen1, relation: connected_to, object: Corridor1}
- {subject: Room11, relation: connected_to, object: Room12}
- {subject: Room13, relation: connected_to, object: Lobby1}
- {subject: Room17, relation: connected_to, object: Room18}
- {subject: Room21, relation: connected_to, object: Corridor22}
- {subject: Room23, relation: connected_to, object: Corridor22}
- {subject: Room25, relation: connected_to, object: Corridor22}
- {subject: Room27, relation: connected_to, object: Corridor22}
- {subject: Lab29, relation: connected_to, object: Corridor22}
- {subject: Room22, relation: connected_to, object: Corridor22}
- {subject: Elevator2, relation: connected_to, object: Corridor22}
- {subject: Room24, relation: connected_to, object: Corridor22}
- {subject: Corridor24, relation: connected_to, object: Corridor22}
- {subject: Room28, relation: connected_to, object: Corridor22}
- {subject: Room30, relation: connected_to, object: Corridor22}
- {subject: Room21, relation: connected_to, object: Room23}
- {subject: Room25, relation: connected_to, object: Room27}
- {subject: Room24, relation: connected_to, object: Corridor24}
- {subject: Corridor24, relation: connected_to, object: Room26}
- {subject: Room28, relation: connected_to, object: Room30}
- subject: Paul's table
  relation: in
  object: Room24
  pose: [11.5, 12.2, 0.0]
- subject: coffee machine
  relation: in
  object: Kitchen1
  pose: [34.5, 8.35, 1.5708]
- subject: charging station
  relation: in
  object: Room12
  pose: [11.5, 3.0, 3.1416]
