# The robot-cell demo of the reactions (3) and (4) of lecture 3.1 (two stations,
# sector mats): the arm runs the lecture path (forward, then backwards: a cyclic
# job) at station A (joint-1 offset 0); station B is the same job turned by
# 150 deg to the far side of the robot. The working-area mat is split into
# 45-deg sector mats (mat_work_<deg>) beyond 1.6 m of the base, mat_work_core
# nearer it. 3 s after the cell simulator is up a person walks through the opening to a fixture
# beside station A (sector mat_work_315) and waits: controlled stop at A, the
# arm turns about joint 1 to B (never towards the person) and works there at
# reduced speed (REACTION_WORK_DISTANT) while the person walks into A's working
# area, stays 3 s and leaves the cell; then the arm stops at B, turns back to A
# and resumes. At 36 s (cell time) the NOT-AUS is pressed for 1 s: shutdown, latched (not
# acknowledged in this demo). The axis control publishes what the job does on
# safe_job_state. Transfers run at 1.0 m/s tool speed (the core default is
# 0.3 m/s) to keep the demo short (about 8 s per transfer instead of 22 s).
nodes:
  - name: arm_sim
    executable: arm_sim_node
    # The start of the lecture path, so the job needs no approach move.
    parameters: {robot: kr160, q0: [0.0, 0.25289159827495133, 0.4716316516305019, 0.0, 0.8462730768894433,
                                    -3.141592653589793]}
  - name: trajectory
    executable: trajectory_node
    parameters: {robot: kr160, start_path: lecture_test}
  - name: axis_control
    executable: axis_control_node
    parameters:
      robot: kr160
      structure: axis_feedforward
      use_safety: true
      safety_timeout: 0.2
      safe_job: true
      job_cycle: reverse
      sector_sensors: [mat_work_000, mat_work_045, mat_work_090, mat_work_135, mat_work_180, mat_work_225,
                       mat_work_315]
      sector_spans_deg: [-22.5, 22.5, 22.5, 67.5, 67.5, 112.5, 112.5, 157.5, 157.5, 202.5, 202.5, 247.5,
                         292.5, 337.5]
      station_names: [A, B]
      station_offsets_deg: [0.0, 150.0]
      offset_range_deg: [0.0, 171.5]
      sector_radius: 1.6
      clearance: 1.193
      distant_override: 0.2
      transfer_speed: 1.0
      transfer_acceleration: 1.0
  - name: cell_sim
    executable: cell_sim_node
    parameters:
      robot: kr160
      sectors: 8
      sector_radius: 1.6
      offset_range_deg: [0.0, 171.5]
      person_start: [1.5, -6.416]
      script_from_first_state: true    # the times below count from the cell's first joint state
      person_t_start: 3.0
      # door, fixture beside A (wait 9 s), into A's working area (3 s), fixture, door, out
      person_waypoints: [1.5, -3.016, 1.4, 0.0,   1.9, -1.2, 1.4, 9.0,    1.75, -0.3, 1.0, 3.0,
                         1.9, -1.2, 1.0, 0.0,   1.5, -3.016, 1.4, 0.0,   1.5, -6.416, 1.4, 0.0]
      estop_press: [36.0, 37.0]
  - name: safety
    executable: safety_node
    # The clock comes from arm_sim, the sensors from cell_sim: judge silence within the sensor stream.
    parameters:
      use_sim_time: true
      clock_check: false
      sensor_names: [curtain_opening, mat_outer, mat_cell, mat_work_core, mat_work_000, mat_work_045, mat_work_090,
                     mat_work_135, mat_work_180, mat_work_225, mat_work_315, estop]
      sensor_kinds: [light_curtain, pressure_mat, pressure_mat, pressure_mat, pressure_mat, pressure_mat,
                     pressure_mat, pressure_mat, pressure_mat, pressure_mat, pressure_mat, estop]
      sensor_zones: [cell, outer, cell, working, working, working, working, working, working, working, working, cell]
      distant_work: true
      sector_sensors: [mat_work_000, mat_work_045, mat_work_090, mat_work_135, mat_work_180, mat_work_225,
                       mat_work_315]
      sector_spans_deg: [-22.5, 22.5, 22.5, 67.5, 67.5, 112.5, 112.5, 157.5, 157.5, 202.5, 202.5, 247.5,
                         292.5, 337.5]
      station_names: [A, B]
      station_offsets_deg: [0.0, 150.0]
      offset_range_deg: [0.0, 171.5]
      sector_radius: 1.6
      clearance: 1.193
  - name: recorder
    package: rki_sim_bridge
    executable: bag_recorder_node
    stop_timeout: 35   # closing a large bag may take longer than --stop-timeout
    parameters:
      output: build/demo/cell_zones_%Y%m%d-%H%M%S/bag   # relative to where the launcher runs
      topics: [/safety_state, /safety_sensors, /safe_job_state, /person, /axis_control_state, /cell_map]
      use_sim_time: true
      compression: zstd
