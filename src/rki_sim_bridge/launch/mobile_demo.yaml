# The main demo (./run.sh): the lecture building with the simulator standing in
# for the robot, and the whole mobile stack as separate processes: odometry,
# fusion (EKF with landmarks), line-map building, topology (routes), and the
# navigator with its goal module (planning per floor, four-zone avoidance,
# elevator rides). mobile_demo sends the robot from Room23 to Room12
# (Room23 -> Corridor22 -> Elevator2 -> Corridor1 -> Room12), prints the
# progress and a summary, and ends the set. A box that is not on the map
# stands in Corridor22 across the planned path (extra_obstacles). The
# recorder writes every topic to an MCAP bag (run.sh sets its output).
nodes:
  - name: mobile_sim
    executable: mobile_sim_node
    parameters:
      speed_factor: 2.0
      extra_obstacles: [2.0, 8.7, 6.8, 9.1, 7.2]
  - name: odometry
    executable: odometry_node
  - name: fusion
    executable: fusion_node
    parameters:
      landmark_file: src/rki_sim_bridge/rki_sim_bridge/worlds/lecture_building.yaml   # relative to the repository root
      initial_pose: [9.0, 3.0, 1.5707963267948966]
      initial_floor: 2
  - name: line_map
    executable: line_map_node
  - name: topology
    executable: topology_node
  - name: navigator
    executable: navigator_node
  - name: recorder
    executable: bag_recorder_node
    stop_timeout: 35   # closing a large bag may take longer than --stop-timeout
    parameters:
      output: build/demo/mobile_demo_%Y%m%d-%H%M%S/bag
  - name: mobile_demo
    executable: mobile_demo_node
    parameters:
      goal: Room12
      summary_file: build/demo/mobile_demo_summary.json   # run.sh puts it next to the bag
