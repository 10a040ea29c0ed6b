# Lecture 3-DOF example (Lecture 3.2, "einfaches Beispiel ... drei
# Freiheitsgrade"): A_1 with alpha_1 = 90 deg and d_1, A_2 with a_2, A_3 with
# a_3. The lecture prints A_3 and 0T_3 for phi_3 = 0 (arm stretched); here
# joint 3 is the revolute elbow, so the printed 0T_3 is the case q_3 = 0.
# The lecture gives only symbols: the lengths, limits and masses below are
# illustrative numbers chosen for this project, not from the lecture.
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
name: lecture_3dof            # robot identifier = file name
description: "Lecture 3.2 three-joint example (base, shoulder, elbow)"  # free text
source: "Adamy, Robotik und Kuenstliche Intelligenz, Lecture 3.2 (A_1, A_2, A_3 example); numbers illustrative"  # provenance
gravity: [0.0, 0.0, -9.81]    # [m/s^2] in frame 0
joints:                       # joint n carries link n (DH frame n)
  - name: base                # joint 1, rotation about z_0
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_1 = q_1 + offset [deg]
    d: 0.5                    # d_1 [m] (lecture symbol d_1)
    a: 0.0                    # a_1 [m]
    alpha_deg: 90.0           # alpha_1 [deg]: A_1 has z_1 = (sin phi_1, -cos phi_1, 0)
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-170.0, 170.0]   # [deg]
      velocity: 180.0             # [deg/s]
      effort: 50.0                # [N m]
    link:
      mass: 5.0                   # [kg]
      com: [0.0, -0.25, 0.0]      # [m] in frame 1 (column below frame 1 origin)
      inertia: [0.11, 0.02, 0.11, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator: null                # not published (illustrative robot)
  - name: shoulder            # joint 2, rotation about z_1
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_2 = q_2 [deg]
    d: 0.0                    # d_2 [m]
    a: 0.4                    # a_2 [m] (lecture symbol a_2)
    alpha_deg: 0.0            # alpha_2 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-120.0, 120.0]   # [deg]
      velocity: 180.0             # [deg/s]
      effort: 40.0                # [N m]
    link:
      mass: 3.0                   # [kg]
      com: [-0.2, 0.0, 0.0]       # [m] in frame 2 (mid of upper arm)
      inertia: [0.002, 0.041, 0.041, 0.0, 0.0, 0.0]  # [kg m^2] thin rod 0.4 m
    actuator: null                # not published
  - name: elbow               # joint 3, rotation about z_2
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_3 = q_3 [deg]; the lecture prints phi_3 = 0
    d: 0.0                    # d_3 [m]
    a: 0.3                    # a_3 [m] (lecture symbol a_3)
    alpha_deg: 0.0            # alpha_3 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-150.0, 150.0]   # [deg]
      velocity: 180.0             # [deg/s]
      effort: 20.0                # [N m]
    link:
      mass: 2.0                   # [kg]
      com: [-0.15, 0.0, 0.0]      # [m] in frame 3 (mid of forearm)
      inertia: [0.001, 0.015, 0.015, 0.0, 0.0, 0.0]  # [kg m^2] thin rod 0.3 m
    actuator: null                # not published
