# Unimation PUMA 560, standard Denavit-Hartenberg convention (Lecture 3.2).
# Kinematics and dynamics as in P. Corke, Robotics Toolbox, mdl_puma560
# ("params of 8/95"), which takes the link inertial parameters from
#   B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and
#   inertial parameters of the PUMA 560 arm", Proc. IEEE ICRA 1986,
# and the motor inertias / gear ratios from
#   P. Corke, B. Armstrong-Helouvry, "A search for consensus among model
#   parameters reported for the PUMA 560 robot", Proc. IEEE ICRA 1994.
# Link 1 has only its inertia about the joint-1 axis identified (mass 0,
# Iyy = 0.35 in frame 1); the tensor therefore does not satisfy the triangle
# inequality and is kept as published.
# Velocity and effort limits are NOT part of these sources: the efforts are
# peak joint torques commonly quoted for the PUMA 560, the velocities are
# assumed round numbers. Check both before using them on hardware.
# ---------------------------------------------------------------------------
# Key reference (same layout in every robot table of rki_manipulator):
#   name          robot identifier, must equal the file name without .yaml
#   description   one line of free text
#   source        where the numbers come from (citation) and how reliable
#   gravity       gravity vector in base frame 0 [m/s^2]; used by dynamics
#   joints        list, joint n carries link n and its DH frame n
#     name        joint name (also used as URDF joint name)
#     type        revolute | prismatic
#     phi_deg     DH rotation about z_{n-1} [deg]; the string q marks the
#                 joint variable (revolute), a number is a constant
#     d           DH translation along z_{n-1} [m]; q for a prismatic joint
#     a           DH translation along x_n [m]
#     alpha_deg   DH twist about x_n [deg]
#     offset      constant added to the joint variable: phi_n = q_n + offset
#                 [deg] (revolute) or d_n = q_n + offset [m] (prismatic)
#     home        nominal configuration, seed of numeric IK [deg or m];
#                 clipped into the position limits
#     limits.position  [lower, upper] of q_n [deg or m], lower <= upper
#     limits.velocity  max |dq_n/dt| [deg/s or m/s], > 0
#     limits.effort    max |tau_n| [N m or N], > 0
#     link.mass        mass m_n of link n [kg], >= 0
#     link.com         centre of mass in DH frame n [m]
#     link.inertia     [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the COM, axes of
#                      DH frame n [kg m^2]; must be symmetric PSD
#     actuator         null if not published, else:
#       motor_inertia  rotor inertia J_m on the motor side [kg m^2]
#                      (lecture 3.3: I_stell = gear_ratio^2 * motor_inertia)
#       gear_ratio     G = motor angle / joint angle [-]; the sign encodes
#                      the motor's direction
# ---------------------------------------------------------------------------
name: puma560                 # robot identifier = file name
description: "Unimation PUMA 560, 6R, spherical wrist"   # free text
source: "Corke mdl_puma560 (Armstrong/Khatib/Burdick 1986; Corke/Armstrong-Helouvry 1994); limits see header"  # provenance
gravity: [0.0, 0.0, -9.81]    # [m/s^2] in frame 0
joints:                       # joint n carries link n (DH frame n)
  - name: j1                  # waist
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_1 = q_1 + offset [deg]
    d: 0.0                    # d_1 [m]
    a: 0.0                    # a_1 [m]
    alpha_deg: 90.0           # alpha_1 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg] (Corke's qz, L-shaped pose)
    limits:
      position: [-160.0, 160.0]   # [deg]
      velocity: 150.0             # [deg/s] assumed
      effort: 97.6                # [N m] commonly quoted peak torque
    link:
      mass: 0.0                   # [kg] not identified (see header)
      com: [0.0, 0.0, 0.0]        # [m] in frame 1
      inertia: [0.0, 0.35, 0.0, 0.0, 0.0, 0.0]  # [kg m^2] only Iyy (about joint-1 axis)
    actuator:
      motor_inertia: 200.0e-6     # J_m [kg m^2]
      gear_ratio: -62.6111        # G [-]
  - name: j2                  # shoulder
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_2 = q_2 [deg]
    d: 0.0                    # d_2 [m]
    a: 0.4318                 # a_2 [m]
    alpha_deg: 0.0            # alpha_2 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-45.0, 225.0]    # [deg]
      velocity: 150.0             # [deg/s] assumed
      effort: 186.4               # [N m] commonly quoted peak torque
    link:
      mass: 17.4                  # [kg]
      com: [-0.3638, 0.006, 0.2275]   # [m] in frame 2
      inertia: [0.13, 0.524, 0.539, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 200.0e-6     # J_m [kg m^2]
      gear_ratio: 107.815         # G [-]
  - name: j3                  # elbow
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_3 = q_3 [deg]
    d: 0.15005                # d_3 [m] (shoulder offset)
    a: 0.0203                 # a_3 [m]
    alpha_deg: -90.0          # alpha_3 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-225.0, 45.0]    # [deg]
      velocity: 150.0             # [deg/s] assumed
      effort: 89.4                # [N m] commonly quoted peak torque
    link:
      mass: 4.8                   # [kg]
      com: [-0.0203, -0.0141, 0.070]  # [m] in frame 3
      inertia: [0.066, 0.086, 0.0125, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 200.0e-6     # J_m [kg m^2]
      gear_ratio: -53.7063        # G [-]
  - name: j4                  # wrist roll
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_4 = q_4 [deg]
    d: 0.4318                 # d_4 [m] (forearm)
    a: 0.0                    # a_4 [m]
    alpha_deg: 90.0           # alpha_4 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-110.0, 170.0]   # [deg]
      velocity: 300.0             # [deg/s] assumed
      effort: 24.2                # [N m] commonly quoted peak torque
    link:
      mass: 0.82                  # [kg]
      com: [0.0, 0.019, 0.0]      # [m] in frame 4
      inertia: [1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 33.0e-6      # J_m [kg m^2]
      gear_ratio: 76.0364         # G [-]
  - name: j5                  # wrist pitch
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_5 = q_5 [deg]
    d: 0.0                    # d_5 [m]
    a: 0.0                    # a_5 [m]
    alpha_deg: -90.0          # alpha_5 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg] (note: q_5 = 0 is the wrist singularity)
    limits:
      position: [-100.0, 100.0]   # [deg]
      velocity: 300.0             # [deg/s] assumed
      effort: 20.1                # [N m] commonly quoted peak torque
    link:
      mass: 0.34                  # [kg]
      com: [0.0, 0.0, 0.0]        # [m] in frame 5
      inertia: [0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 33.0e-6      # J_m [kg m^2]
      gear_ratio: 71.923          # G [-]
  - name: j6                  # flange roll
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_6 = q_6 [deg]
    d: 0.0                    # d_6 [m] (flange at the wrist centre, as Corke)
    a: 0.0                    # a_6 [m]
    alpha_deg: 0.0            # alpha_6 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-266.0, 266.0]   # [deg]
      velocity: 300.0             # [deg/s] assumed
      effort: 21.3                # [N m] commonly quoted peak torque
    link:
      mass: 0.09                  # [kg]
      com: [0.0, 0.0, 0.032]      # [m] in frame 6
      inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 33.0e-6      # J_m [kg m^2]
      gear_ratio: 76.686          # G [-]
