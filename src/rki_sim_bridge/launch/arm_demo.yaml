# The arm demo: the KR-160-class arm simulator (lockstep with the controller),
# the trajectory node publishing the lecture-style test path at start-up, and
# the axis control with one of the five structures (override with
# --set axis_control.structure=decoupled). arm_demo measures the tool deviation
# of the trajectory and ends the set after it (./run.sh arm runs this once per
# structure and records each run).
nodes:
  - name: arm_sim
    package: rki_sim_bridge
    executable: arm_sim_node
    parameters: {robot: kr160, q0: [0.0, 0.3490658503988659, 0.17453292519943295, 0.0, 1.0471975511965976, 0.0]}
  - name: trajectory
    package: rki_manipulator
    executable: trajectory_node
    parameters: {robot: kr160, start_path: lecture_test}
  - name: axis_control
    package: rki_manipulator
    executable: axis_control_node
    parameters: {robot: kr160, structure: axis_feedforward}
  - name: recorder
    package: rki_sim_bridge
    executable: bag_recorder_node
    stop_timeout: 35   # closing a large bag may take longer than --stop-timeout
    parameters:
      output: build/demo/arm_demo_%Y%m%d-%H%M%S/bag
      topics: [/joint_states, /joint_trajectory, /axis_control_state, /current_command, /effort_command]
      use_sim_time: true
      compression: zstd
  - name: arm_demo
    package: rki_sim_bridge
    executable: arm_demo_node
