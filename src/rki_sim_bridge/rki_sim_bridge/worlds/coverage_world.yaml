# Coverage world: an office (10 m x 8 m) and a storeroom (4 m x 8 m) with furniture, for the
# area-covering path planning of Lecture 2.4 (Henrich & Graf) and cell decompositions.
# Format: see ../../WORLD_FORMAT.md. Units: metres, radians. One floor (number 0).
format: rki_world
version: 1
name: coverage_world
description: >-
  Furnished office and storeroom joined by a 0.9 m door; tables and cabinets as mapped
  polygonal obstacles, one unmapped chair.
floors:
  - {number: 0, name: ground floor}
start:
  region: Office
  pose: [5.0, 1.0, 0.0]

walls:
  - {name: outer, floor: 0, closed: true, points: [[0, 0], [14, 0], [14, 8], [0, 8]]}
  # Partition office | storeroom with the door gap y = 6.05 .. 6.95 (door centre y = 6.5).
  - {name: partition_south, floor: 0, points: [[10, 0], [10, 6.05]]}
  - {name: partition_north, floor: 0, points: [[10, 6.95], [10, 8]]}

regions:
  - {name: Office, type: room, floor: 0, rect: [0, 0, 10, 8]}
  - {name: Storeroom, type: room, floor: 0, rect: [10, 0, 14, 8]}

doors:
  - {name: door_Office_Storeroom, regions: [Office, Storeroom], position: [10, 6.5], width: 0.9}

obstacles:
  # Office furniture
  - {name: desk_1, floor: 0, box: {center: [2.5, 3.0], size: [1.6, 0.8]}}
  - {name: desk_2, floor: 0, box: {center: [2.5, 5.2], size: [1.6, 0.8]}}
  - name: round_table      # octagon of circumradius 0.65 m around (6.8, 3.2)
    floor: 0
    polygon: [[7.45, 3.2], [7.26, 3.66], [6.8, 3.85], [6.34, 3.66], [6.15, 3.2], [6.34, 2.74],
              [6.8, 2.55], [7.26, 2.74]]
  - {name: desk_3, floor: 0, box: {center: [7.2, 5.8], size: [1.4, 0.7], yaw: 0.35}}
  - {name: cabinet_north, floor: 0, rect: [0.0, 7.4, 2.0, 8.0]}
  - {name: cabinet_east, floor: 0, rect: [9.4, 0.0, 10.0, 1.6]}
  # Storeroom shelving
  - {name: shelf_south, floor: 0, rect: [10.0, 0.0, 14.0, 0.6]}
  - {name: shelf_east, floor: 0, rect: [13.4, 2.0, 14.0, 5.0]}
  - {name: crate, floor: 0, rect: [11.5, 3.0, 12.3, 3.8]}

unmapped_obstacles:
  - {name: chair, floor: 0, rect: [4.6, 6.5, 5.1, 7.0]}

objects:
  - {name: meeting table, kind: table, region: Office, pose: [6.8, 3.2, 0.0], obstacle: round_table}

landmarks:
  - {id: 1, floor: 0, x: 5.0, y: 0.0}
  - {id: 2, floor: 0, x: 0.0, y: 4.0}
  - {id: 3, floor: 0, x: 5.0, y: 8.0}
  - {id: 4, floor: 0, x: 10.0, y: 3.0}
  - {id: 5, floor: 0, x: 12.0, y: 8.0}
  - {id: 6, floor: 0, x: 14.0, y: 6.5}
