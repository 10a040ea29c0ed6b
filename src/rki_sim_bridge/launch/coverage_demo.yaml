# The coverage demo (./run.sh coverage): the furnished office of the coverage
# world, odometry and fusion, and coverage_node driving its own path
# (direct_drive: turn on the spot, then straight, 5 cm beyond the footprint
# off the walls; the navigator's zones would keep it 30 cm off them).
# coverage_demo asks for Henrich & Graf coverage of the Office on its known
# map; the chair that is not on the map is found in the scans while driving
# and the rest of the room is replanned around it. At the end it prints the
# cells driven and the swept share of the free area (from ground truth) and
# ends the set. The recorder writes every topic.
nodes:
  - name: mobile_sim
    executable: mobile_sim_node
    parameters:
      world: coverage_world
      speed_factor: 3.0
  - name: odometry
    executable: odometry_node
  - name: fusion
    executable: fusion_node
    parameters:
      landmark_file: src/rki_sim_bridge/rki_sim_bridge/worlds/coverage_world.yaml   # relative to the repository root
      initial_pose: [5.0, 1.0, 0.0]
      initial_floor: 0
  - name: coverage
    executable: coverage_node
    parameters:
      drive: false
      direct_drive: true
      waypoint_margin: 0.05
      use_sim_time: true   # its 20 Hz drive loop runs in simulated time, at any speed factor
  - name: recorder
    executable: bag_recorder_node
    stop_timeout: 35   # closing a large bag may take longer than --stop-timeout
    parameters:
      output: build/demo/coverage_demo_%Y%m%d-%H%M%S/bag
  - name: coverage_demo
    executable: coverage_demo_node
    parameters:
      world: coverage_world
      region: Office
      summary_file: build/demo/coverage_demo_summary.json   # run.sh puts it next to the bag
