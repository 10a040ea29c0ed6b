# The arm demo: the KR-160-class arm simulator (lockstep with the controller),
# the trajectory node publishing the lecture-style test path at start-up, and
# the axis control with one of the five structures (override with
# --set axis_control.structure=decoupled).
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
