# The robot-cell safety demo (lecture 3.1): the arm runs the lecture path with
# the safety-aware axis control; at 6 s (arm time) a person walks from outside
# through the opening into the working area, stays 2 s and leaves. The safety
# node reduces speed while the person is in the cell and stops the arm
# (braking along the path, then hold) while they are near the working area.
nodes:
  - name: arm_sim
    executable: arm_sim_node
    parameters: {robot: kr160, q0: [0.0, 0.3490658503988659, 0.17453292519943295, 0.0, 1.0471975511965976, 0.0]}
  - name: trajectory
    executable: trajectory_node
    parameters: {robot: kr160, start_path: lecture_test, move_duration: 2.0}
  - name: axis_control
    executable: axis_control_node
    parameters: {robot: kr160, structure: axis_feedforward, use_safety: true, safety_timeout: 0.2}
  - name: cell_sim
    executable: cell_sim_node
    parameters:
      robot: kr160
      person_start: [1.5, -6.4]
      person_t_start: 6.0
      person_waypoints: [1.5, -3.0, 1.4, 0.0,   1.5, -0.8, 1.0, 2.0,   1.5, -3.0, 1.4, 0.0,   1.5, -6.4, 1.4, 0.0]
  - name: safety
    executable: safety_node
    # The clock comes from arm_sim, the sensors from cell_sim: judge silence within the sensor stream.
    parameters: {use_sim_time: true, clock_check: false}
