# Lecture building: the two-storey office building of the lecture's route example
#   Raum23 -> Flur22 -> Fahrstuhl2 -> Flur1 -> Raum12   (Lecture 2.3, Topologische Weltmodellierung)
# Format: see ../../WORLD_FORMAT.md. Units: metres, radians. Floors 1 and 2 share the
# outer shell (36 m x 14 m); each has a 36 m long, 2 m wide corridor along y = 6..8 with rooms
# (6 m deep) to the south and north, an elevator cabin (2.5 m x 2.5 m) at x = 6..8.5 on both
# floors, narrow connecting doors (0.8-0.85 m) between some rooms (several routes), dead ends
# (Room22, Corridor24 -> Room26), a glass pane between Corridor22 and Lab29, landmarks every
# 3 m along the corridors and one per room, and unmapped boxes in both corridors.
format: rki_world
version: 1
name: lecture_building
description: >-
  Two-floor office building for the route Room23 -> Corridor22 -> Elevator2 -> Elevator1 ->
  Corridor1 -> Room12 of the lecture (Adamy, Robotik und Kuenstliche Intelligenz, 2.3).
floors:
  - {number: 1, name: ground floor}
  - {number: 2, name: first floor}
start:
  region: Room23
  pose: [9.0, 3.0, 1.5707963267948966]   # centre of Room23, facing its door (north)

# Walls: zero-thickness polylines. Door openings are gaps of exactly the door width.
walls:
  # ---- floor 1 ----
  - {name: f1_outer, floor: 1, closed: true, points: [[0, 0], [36, 0], [36, 14], [0, 14]]}
  - {name: f1_corridor_south_0, floor: 1, points: [[0, 6], [4.05, 6]]}
  - {name: f1_corridor_south_1, floor: 1, points: [[4.95, 6], [10.05, 6]]}
  - {name: f1_corridor_south_2, floor: 1, points: [[10.95, 6], [16.05, 6]]}
  - {name: f1_corridor_south_3, floor: 1, points: [[16.95, 6], [19.2, 6]]}
  - {name: f1_corridor_south_4, floor: 1, points: [[20.8, 6], [27.2, 6]]}
  - {name: f1_corridor_south_5, floor: 1, points: [[28.8, 6], [31.05, 6]]}
  - {name: f1_corridor_south_6, floor: 1, points: [[31.95, 6], [36, 6]]}
  - {name: f1_corridor_north_0, floor: 1, points: [[0, 8], [4.05, 8]]}
  - {name: f1_corridor_north_1, floor: 1, points: [[4.95, 8], [6.7, 8]]}
  - {name: f1_corridor_north_2, floor: 1, points: [[7.8, 8], [9.55, 8]]}
  - {name: f1_corridor_north_3, floor: 1, points: [[10.45, 8], [16.55, 8]]}
  - {name: f1_corridor_north_4, floor: 1, points: [[17.45, 8], [23.55, 8]]}
  - {name: f1_corridor_north_5, floor: 1, points: [[24.45, 8], [30.55, 8]]}
  - {name: f1_corridor_north_6, floor: 1, points: [[31.45, 8], [36, 8]]}
  - {name: f1_x6_y0_0, floor: 1, points: [[6, 0], [6, 2.6]]}
  - {name: f1_x6_y0_1, floor: 1, points: [[6, 3.4], [6, 6]]}
  - {name: f1_x12_y0_0, floor: 1, points: [[12, 0], [12, 6]]}
  - {name: f1_x18_y0_0, floor: 1, points: [[18, 0], [18, 2.55]]}
  - {name: f1_x18_y0_1, floor: 1, points: [[18, 3.45], [18, 6]]}
  - {name: f1_x30_y0_0, floor: 1, points: [[30, 0], [30, 6]]}
  - {name: f1_x6_y8_0, floor: 1, points: [[6, 8], [6, 14]]}
  - {name: f1_x8_5_y8_0, floor: 1, points: [[8.5, 8], [8.5, 14]]}
  - {name: f1_x14_5_y8_0, floor: 1, points: [[14.5, 8], [14.5, 10.6]]}
  - {name: f1_x14_5_y8_1, floor: 1, points: [[14.5, 11.4], [14.5, 14]]}
  - {name: f1_x20_5_y8_0, floor: 1, points: [[20.5, 8], [20.5, 14]]}
  - {name: f1_x28_5_y8_0, floor: 1, points: [[28.5, 8], [28.5, 14]]}
  - {name: f1_elevator_back, floor: 1, points: [[6, 10.5], [8.5, 10.5]]}
  # ---- floor 2 ----
  - {name: f2_outer, floor: 2, closed: true, points: [[0, 0], [36, 0], [36, 14], [0, 14]]}
  - {name: f2_corridor_south_0, floor: 2, points: [[0, 6], [4.05, 6]]}
  - {name: f2_corridor_south_1, floor: 2, points: [[4.95, 6], [10.05, 6]]}
  - {name: f2_corridor_south_2, floor: 2, points: [[10.95, 6], [13.05, 6]]}
  - {name: f2_corridor_south_3, floor: 2, points: [[13.95, 6], [22.05, 6]]}
  - {name: f2_corridor_south_4, floor: 2, points: [[22.95, 6], [24.9, 6]]}
  - {name: f2_corridor_south_5, floor: 2, points: [[26.1, 6], [28, 6]]}
  - {name: f2_corridor_south_6, floor: 2, glass: true, points: [[28, 6], [34, 6]]}
  - {name: f2_corridor_south_7, floor: 2, points: [[34, 6], [36, 6]]}
  - {name: f2_corridor_north_0, floor: 2, points: [[0, 8], [4.05, 8]]}
  - {name: f2_corridor_north_1, floor: 2, points: [[4.95, 8], [6.7, 8]]}
  - {name: f2_corridor_north_2, floor: 2, points: [[7.8, 8], [9.55, 8]]}
  - {name: f2_corridor_north_3, floor: 2, points: [[10.45, 8], [14.5, 8]]}
  - {name: f2_corridor_north_4, floor: 2, points: [[16.5, 8], [23.55, 8]]}
  - {name: f2_corridor_north_5, floor: 2, points: [[24.45, 8], [29.55, 8]]}
  - {name: f2_corridor_north_6, floor: 2, points: [[30.45, 8], [36, 8]]}
  - {name: f2_x6_y0_0, floor: 2, points: [[6, 0], [6, 2.6]]}
  - {name: f2_x6_y0_1, floor: 2, points: [[6, 3.4], [6, 6]]}
  - {name: f2_x12_y0_0, floor: 2, points: [[12, 0], [12, 6]]}
  - {name: f2_x18_y0_0, floor: 2, points: [[18, 0], [18, 2.6]]}
  - {name: f2_x18_y0_1, floor: 2, points: [[18, 3.4], [18, 6]]}
  - {name: f2_x24_y0_0, floor: 2, points: [[24, 0], [24, 6]]}
  - {name: f2_x6_y8_0, floor: 2, points: [[6, 8], [6, 14]]}
  - {name: f2_x8_5_y8_0, floor: 2, points: [[8.5, 8], [8.5, 14]]}
  - {name: f2_x14_5_y8_0, floor: 2, points: [[14.5, 8], [14.5, 10.55]]}
  - {name: f2_x14_5_y8_1, floor: 2, points: [[14.5, 11.45], [14.5, 14]]}
  - {name: f2_x16_5_y8_0, floor: 2, points: [[16.5, 8], [16.5, 11.575]]}
  - {name: f2_x16_5_y8_1, floor: 2, points: [[16.5, 12.425], [16.5, 14]]}
  - {name: f2_x22_5_y8_0, floor: 2, points: [[22.5, 8], [22.5, 14]]}
  - {name: f2_x28_5_y8_0, floor: 2, points: [[28.5, 8], [28.5, 10.6]]}
  - {name: f2_x28_5_y8_1, floor: 2, points: [[28.5, 11.4], [28.5, 14]]}
  - {name: f2_elevator_back, floor: 2, points: [[6, 10.5], [8.5, 10.5]]}

# Regions: free-space nodes of the topological map; they tile the reachable floor area.
regions:
  # ---- floor 1 ----
  - {name: Corridor1, type: corridor, floor: 1, rect: [0, 6, 36, 8]}
  - {name: Room11, type: room, floor: 1, rect: [0, 0, 6, 6]}
  - {name: Room12, type: room, floor: 1, rect: [6, 0, 12, 6]}
  - {name: Room13, type: room, floor: 1, rect: [12, 0, 18, 6]}
  - {name: Lobby1, type: room, floor: 1, rect: [18, 0, 30, 6]}
  - {name: Room15, type: room, floor: 1, rect: [30, 0, 36, 6]}
  - {name: Room16, type: room, floor: 1, rect: [0, 8, 6, 14]}
  - {name: Elevator1, type: elevator, floor: 1, rect: [6, 8, 8.5, 10.5]}
  - {name: Room17, type: room, floor: 1, rect: [8.5, 8, 14.5, 14]}
  - {name: Room18, type: room, floor: 1, rect: [14.5, 8, 20.5, 14]}
  - {name: Room19, type: room, floor: 1, rect: [20.5, 8, 28.5, 14]}
  - {name: Kitchen1, type: room, floor: 1, rect: [28.5, 8, 36, 14]}
  # ---- floor 2 ----
  - {name: Corridor22, type: corridor, floor: 2, rect: [0, 6, 36, 8]}
  - {name: Room21, type: room, floor: 2, rect: [0, 0, 6, 6]}
  - {name: Room23, type: room, floor: 2, rect: [6, 0, 12, 6]}
  - {name: Room25, type: room, floor: 2, rect: [12, 0, 18, 6]}
  - {name: Room27, type: room, floor: 2, rect: [18, 0, 24, 6]}
  - {name: Lab29, type: room, floor: 2, rect: [24, 0, 36, 6]}
  - {name: Room22, type: room, floor: 2, rect: [0, 8, 6, 14]}
  - {name: Elevator2, type: elevator, floor: 2, rect: [6, 8, 8.5, 10.5]}
  - {name: Room24, type: room, floor: 2, rect: [8.5, 8, 14.5, 14]}
  - {name: Corridor24, type: corridor, floor: 2, rect: [14.5, 8, 16.5, 14]}
  - {name: Room26, type: room, floor: 2, rect: [16.5, 8, 22.5, 14]}
  - {name: Room28, type: room, floor: 2, rect: [22.5, 8, 28.5, 14]}
  - {name: Room30, type: room, floor: 2, rect: [28.5, 8, 36, 14]}

# Doors: edges of the topological map (position = centre of the opening on the shared wall).
doors:
  # ---- floor 1 ----
  - {name: door_Room11_Corridor1, regions: [Room11, Corridor1], position: [4.5, 6], width: 0.9}
  - {name: door_Room12_Corridor1, regions: [Room12, Corridor1], position: [10.5, 6], width: 0.9}
  - {name: door_Room13_Corridor1, regions: [Room13, Corridor1], position: [16.5, 6], width: 0.9}
  - {name: door_Lobby1_Corridor1, regions: [Lobby1, Corridor1], position: [20, 6], width: 1.6}
  - {name: door_Lobby1_Corridor1_2, regions: [Lobby1, Corridor1], position: [28, 6], width: 1.6}
  - {name: door_Room15_Corridor1, regions: [Room15, Corridor1], position: [31.5, 6], width: 0.9}
  - {name: door_Room16_Corridor1, regions: [Room16, Corridor1], position: [4.5, 8], width: 0.9}
  - {name: door_Elevator1_Corridor1, regions: [Elevator1, Corridor1], position: [7.25, 8], width: 1.1}
  - {name: door_Room17_Corridor1, regions: [Room17, Corridor1], position: [10, 8], width: 0.9}
  - {name: door_Room18_Corridor1, regions: [Room18, Corridor1], position: [17, 8], width: 0.9}
  - {name: door_Room19_Corridor1, regions: [Room19, Corridor1], position: [24, 8], width: 0.9}
  - {name: door_Kitchen1_Corridor1, regions: [Kitchen1, Corridor1], position: [31, 8], width: 0.9}
  - {name: door_Room11_Room12, regions: [Room11, Room12], position: [6, 3], width: 0.8}
  - {name: door_Room13_Lobby1, regions: [Room13, Lobby1], position: [18, 3], width: 0.9}
  - {name: door_Room17_Room18, regions: [Room17, Room18], position: [14.5, 11], width: 0.8}
  # ---- floor 2 ----
  - {name: door_Room21_Corridor22, regions: [Room21, Corridor22], position: [4.5, 6], width: 0.9}
  - {name: door_Room23_Corridor22, regions: [Room23, Corridor22], position: [10.5, 6], width: 0.9}
  - {name: door_Room25_Corridor22, regions: [Room25, Corridor22], position: [13.5, 6], width: 0.9}
  - {name: door_Room27_Corridor22, regions: [Room27, Corridor22], position: [22.5, 6], width: 0.9}
  - {name: door_Lab29_Corridor22, regions: [Lab29, Corridor22], position: [25.5, 6], width: 1.2}
  - {name: door_Room22_Corridor22, regions: [Room22, Corridor22], position: [4.5, 8], width: 0.9}
  - {name: door_Elevator2_Corridor22, regions: [Elevator2, Corridor22], position: [7.25, 8], width: 1.1}
  - {name: door_Room24_Corridor22, regions: [Room24, Corridor22], position: [10, 8], width: 0.9}
  - {name: door_Corridor24_Corridor22, regions: [Corridor24, Corridor22], position: [15.5, 8], width: 2}
  - {name: door_Room28_Corridor22, regions: [Room28, Corridor22], position: [24, 8], width: 0.9}
  - {name: door_Room30_Corridor22, regions: [Room30, Corridor22], position: [30, 8], width: 0.9}
  - {name: door_Room21_Room23, regions: [Room21, Room23], position: [6, 3], width: 0.8}
  - {name: door_Room25_Room27, regions: [Room25, Room27], position: [18, 3], width: 0.8}
  - {name: door_Room24_Corridor24, regions: [Room24, Corridor24], position: [14.5, 11], width: 0.9}
  - {name: door_Corridor24_Room26, regions: [Corridor24, Room26], position: [16.5, 12], width: 0.85}
  - {name: door_Room28_Room30, regions: [Room28, Room30], position: [28.5, 11], width: 0.8}

# Elevator: a robot standing still in Elevator2 that requests floor 1 arrives in Elevator1
# (same pose relative to the cabin centroid) after `delay` seconds, and vice versa.
elevators:
  - {name: Elevator2, regions: [Elevator1, Elevator2], delay: 8.0}   # the lecture's Fahrstuhl2: one node of the topological map

# Mapped furniture (in the map the planners see).
obstacles:
  - {name: paul_table, floor: 2, box: {center: [11.5, 12.2], size: [1.6, 0.8], yaw: 0.0}}
  - {name: room24_cabinet, floor: 2, rect: [8.5, 13.4, 10.1, 14.0]}
  - {name: room21_desk, floor: 2, rect: [0.5, 0.5, 2.1, 1.3]}
  - {name: lab29_bench_1, floor: 2, rect: [26.0, 1.0, 34.0, 1.8]}
  - {name: lab29_bench_2, floor: 2, rect: [26.0, 3.4, 31.0, 4.2]}
  - {name: lobby1_pillar_1, floor: 1, rect: [22.8, 2.8, 23.2, 3.2]}
  - {name: lobby1_pillar_2, floor: 1, rect: [25.8, 2.8, 26.2, 3.2]}
  - {name: kitchen1_counter, floor: 1, rect: [33.0, 8.0, 36.0, 8.7]}
  - {name: room12_desk, floor: 1, box: {center: [9.0, 1.0], size: [1.6, 0.8], yaw: 0.0}}

# Not in the map: for obstacle detection and avoidance (Lecture 2.1, zones).
unmapped_obstacles:
  - {name: corridor22_box, floor: 2, rect: [20.0, 6.05, 20.6, 6.65]}
  - {name: corridor22_trolley, floor: 2, box: {center: [28.0, 7.45], size: [0.9, 0.5], yaw: 0.0}}
  - {name: corridor1_bin, floor: 1, rect: [13.0, 7.3, 13.5, 7.95]}

# Semantic model: "In Raum 2 steht Paul's Tisch" (Lecture 2.3, Semantische Weltmodelle).
objects:
  - {name: "Paul's table", kind: table, region: Room24, pose: [11.5, 12.2, 0.0], obstacle: paul_table}
  - {name: coffee machine, kind: appliance, region: Kitchen1, pose: [34.5, 8.35, 1.5707963267948966], obstacle: kitchen1_counter}
  - {name: charging station, kind: dock, region: Room12, pose: [11.5, 3.0, 3.141592653589793]}

# Artificial landmarks (Lecture 2.1, Positionsbestimmung): reflector marks on walls.
landmarks:
  # ---- floor 1: corridor every 3 m, then one per room ----
  - {id: 100, floor: 1, x: 2, y: 6}
  - {id: 101, floor: 1, x: 5.5, y: 8}
  - {id: 102, floor: 1, x: 8, y: 6}
  - {id: 103, floor: 1, x: 11, y: 8}
  - {id: 104, floor: 1, x: 14, y: 6}
  - {id: 105, floor: 1, x: 16, y: 8}
  - {id: 106, floor: 1, x: 20, y: 8}
  - {id: 107, floor: 1, x: 23, y: 8}
  - {id: 108, floor: 1, x: 26, y: 6}
  - {id: 109, floor: 1, x: 29, y: 8}
  - {id: 110, floor: 1, x: 32.5, y: 6}
  - {id: 111, floor: 1, x: 35, y: 8}
  - {id: 112, floor: 1, x: 3, y: 0}   # Room11, back wall
  - {id: 113, floor: 1, x: 9, y: 0}   # Room12, back wall
  - {id: 114, floor: 1, x: 15, y: 0}   # Room13, back wall
  - {id: 115, floor: 1, x: 24, y: 0}   # Lobby1, back wall
  - {id: 116, floor: 1, x: 33, y: 0}   # Room15, back wall
  - {id: 117, floor: 1, x: 3, y: 14}   # Room16, back wall
  - {id: 118, floor: 1, x: 7.25, y: 10.5}   # Elevator1, back wall
  - {id: 119, floor: 1, x: 11.5, y: 14}   # Room17, back wall
  - {id: 120, floor: 1, x: 17.5, y: 14}   # Room18, back wall
  - {id: 121, floor: 1, x: 24.5, y: 14}   # Room19, back wall
  - {id: 122, floor: 1, x: 32.25, y: 14}   # Kitchen1, back wall
  # ---- floor 2: corridor every 3 m, then one per room ----
  - {id: 200, floor: 2, x: 2, y: 6}
  - {id: 201, floor: 2, x: 5.5, y: 8}
  - {id: 202, floor: 2, x: 8, y: 6}
  - {id: 203, floor: 2, x: 11, y: 8}
  - {id: 204, floor: 2, x: 15, y: 6}
  - {id: 205, floor: 2, x: 17, y: 8}
  - {id: 206, floor: 2, x: 20, y: 6}
  - {id: 207, floor: 2, x: 23, y: 8}
  - {id: 208, floor: 2, x: 26.5, y: 6}
  - {id: 209, floor: 2, x: 29, y: 8}
  - {id: 210, floor: 2, x: 32, y: 8}
  - {id: 211, floor: 2, x: 35, y: 8}
  - {id: 212, floor: 2, x: 3, y: 0}   # Room21, back wall
  - {id: 213, floor: 2, x: 9, y: 0}   # Room23, back wall
  - {id: 214, floor: 2, x: 15, y: 0}   # Room25, back wall
  - {id: 215, floor: 2, x: 21, y: 0}   # Room27, back wall
  - {id: 216, floor: 2, x: 30, y: 0}   # Lab29, back wall
  - {id: 217, floor: 2, x: 3, y: 14}   # Room22, back wall
  - {id: 218, floor: 2, x: 7.25, y: 10.5}   # Elevator2, back wall
  - {id: 219, floor: 2, x: 11.5, y: 14}   # Room24, back wall
  - {id: 220, floor: 2, x: 15.5, y: 14}   # Corridor24, back wall
  - {id: 221, floor: 2, x: 19.5, y: 14}   # Room26, back wall
  - {id: 222, floor: 2, x: 25.5, y: 14}   # Room28, back wall
  - {id: 223, floor: 2, x: 32.25, y: 14}   # Room30, back wall
