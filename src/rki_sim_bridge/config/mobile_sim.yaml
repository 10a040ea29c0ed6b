# Parameters of mobile_sim_node (rki_sim_bridge). Every key is shown with its
# default; the comment above it says what it means and its unit. Pass this file
# with --ros-args --params-file config/mobile_sim.yaml, or set single keys with -p.
# The simulator core validates the values: a wrong one stops start-up with a
# message naming the key and the valid range.
mobile_sim:
  ros__parameters:
    # World: a shipped world (lecture_building, coverage_world) or a YAML path. A missing or
    # malformed file stops start-up naming the file and entry.
    world: "lecture_building"
    # Start pose [x, y, yaw] in the map frame [m, m, rad]; one value (the default) takes the
    # world's start pose.
    start_pose: [0.0]
    # Start floor; -1 takes the world's start floor.
    start_floor: -1
    # Simulated seconds per wall-clock second; 0 runs as fast as possible.
    speed_factor: 1.0
    # Largest lag behind the wall clock [s] before the simulator stops catching up and warns (it
    # then runs slower than asked).
    max_lag: 0.5
    # Simulated time advanced per callback when running as fast as possible [s].
    fast_chunk: 0.02
    # Publish /clock with the simulated time.
    publish_clock: true
    # Frame of ground truth and the world map.
    map_frame: "map"
    # Frame of the robot body (bumper, sonar ring).
    base_frame: "base_link"
    # Frame of the laser scanner.
    laser_frame: "laser"
    # Frame of the gyro.
    imu_frame: "imu_link"
    # Frame of sonar transducer i is this prefix followed by i.
    sonar_frame_prefix: "sonar_"
    # Joint names of the left and right wheel.
    wheel_joints: ["wheel_left_joint", "wheel_right_joint"]
    # Seed of all random streams.
    seed: 0
    # Rate of the fixed internal integration step [Hz].
    internal_rate_hz: 200.0
    # Radius of the circular footprint [m].
    robot_radius: 0.25
    # Validity radius of one collision broad-phase rebuild [m].
    collision_margin: 0.5
    # Rate of scheduled ground-truth samples [Hz] (0 = on demand).
    ground_truth_rate_hz: 50.0
    # Nominal wheel radius r used by the controller and odometry [m].
    drive.wheel_radius: 0.08
    # Nominal distance L between the wheel contact points [m].
    drive.track_width: 0.4
    # True left radius / nominal radius [-] (1.0 = no mismatch).
    drive.left_radius_scale: 1.0
    # True right radius / nominal radius [-].
    drive.right_radius_scale: 1.0
    # True track width / nominal track width [-].
    drive.track_width_scale: 1.0
    # Standard deviation of the per-step longitudinal slip fraction of each wheel [-]; 0
    # disables slip. Slip is clipped to [-0.5, 0.5].
    drive.slip_std: 0.0
    # |v| limit [m/s].
    drive.max_linear_speed: 1.0
    # |omega| limit [rad/s].
    drive.max_angular_speed: 2.5
    # |dv/dt| limit [m/s^2] (inf = none).
    drive.max_linear_accel: 1.5
    # |domega/dt| limit [rad/s^2] (inf = none).
    drive.max_angular_accel: 5.0
    # Per-wheel rate limit [rad/s]; a command that would exceed it is scaled down preserving its
    # curvature v/omega.
    drive.max_wheel_rate: 20.0
    # A command older than this is replaced by (0, 0) [s].
    drive.cmd_timeout: 0.5
    # Finite commands beyond reject_factor times the speed limits are rejected as absurd (e.g.
    # mm/s sent as m/s) instead of clamped [-].
    drive.reject_factor: 10.0
    # Sample rate [Hz] (0 = only on demand).
    encoders.rate_hz: 50.0
    # Counts per wheel revolution after quadrature decoding [-].
    encoders.ticks_per_rev: 4096
    # Sample rate [Hz].
    gyro.rate_hz: 50.0
    # White-noise standard deviation per sample [rad/s].
    gyro.noise_std: 0.002
    # Mean initial bias [rad/s].
    gyro.bias: 0.0
    # Standard deviation of the random initial bias [rad/s].
    gyro.bias_std: 0.001
    # Bias random-walk intensity [rad/s/sqrt(s)].
    gyro.bias_walk: 0.0001
    # Relative scale-factor error [-].
    gyro.scale_error: 0.0
    # Scan rate [Hz].
    laser.rate_hz: 10.0
    # First beam angle relative to the scanner heading [rad].
    laser.angle_min: -1.5707963267948966
    # Last beam angle [rad].
    laser.angle_max: 1.5707963267948966
    # Number of beams [-].
    laser.num_beams: 181
    # Minimum measurable range [m]; closer returns give -inf.
    laser.range_min: 0.05
    # Maximum range [m]; no return within it gives +inf.
    laser.range_max: 20.0
    # Gaussian range noise [m].
    laser.noise_std: 0.01
    # Probability that a beam is invalid (NaN) [-].
    laser.dropout_prob: 0.0
    # Scanner position ahead of the robot centre [m].
    laser.mount_x: 0.0
    # Scanner position left of the robot centre [m].
    laser.mount_y: 0.0
    # Scanner heading relative to the robot heading [rad].
    laser.mount_yaw: 0.0
    # Ring sample rate [Hz] (all sensors at once).
    sonar.rate_hz: 10.0
    # Number of sensors [-].
    sonar.num_sensors: 16
    # Bearing of sensor 0 relative to the heading [rad].
    sonar.first_bearing: 0.0
    # Distance of the transducers from the robot centre [m].
    sonar.ring_radius: 0.25
    # Full opening angle of the beam cone [rad], < pi.
    sonar.cone_angle: 0.4363323129985824
    # Minimum range [m]; closer echoes give -inf.
    sonar.range_min: 0.05
    # Maximum range [m]; no echo within it gives +inf.
    sonar.range_max: 5.0
    # Gaussian range noise [m].
    sonar.noise_std: 0.01
    # Probability that a reading is invalid (NaN) [-].
    sonar.dropout_prob: 0.0
    # Enable the specular-reflection failure.
    sonar.specular: false
    # Incidence angle beyond which no echo returns [rad].
    sonar.max_incidence: 0.6981317007977318
    # Sample rate [Hz]; each sample reports every contact since the last one.
    bumper.rate_hz: 50.0
    # Number of switch sectors around the belt [-].
    bumper.num_sectors: 8
    # Gap below which a segment counts as touching [m].
    bumper.contact_tolerance: 0.002
    # Sample rate [Hz].
    landmarks.rate_hz: 5.0
    # Landmarks farther than this are not seen [m].
    landmarks.max_range: 8.0
    # Full field of view centred on the heading [rad] (2 pi = all around).
    landmarks.fov: 6.283185307179586
    # Gaussian range noise [m].
    landmarks.range_std: 0.02
    # Gaussian bearing noise [rad].
    landmarks.bearing_std: 0.017453292519943295
    # Probability that a visible landmark is reported [-].
    landmarks.detection_prob: 1.0
    # Require that no opaque segment blocks the view (glass is transparent).
    landmarks.line_of_sight: true
