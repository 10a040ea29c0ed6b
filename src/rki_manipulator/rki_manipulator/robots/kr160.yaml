# Heavy-duty 6R industrial arm of the class of the KUKA KR 160 (the lecture
# uses a "KUKA 160/15" in Lecture 3.4). Standard DH (Lecture 3.2), spherical
# wrist. THESE ARE NOT KUKA'S DATA: link lengths are of that class
# (a_1 = 0.35 m, a_2 = 1.25 m, a_3 = -0.055 m, d_4 = 1.1 m), masses, inertias
# (rod/box estimates), limits, motor inertias and gear ratios are plausible
# values chosen for this project.
# Frames: q = 0 has the upper arm vertical (offset of joint 2 = -90 deg), the
# forearm horizontal along x_0 and the flange pointing along x_0.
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
name: kr160                   # robot identifier = file name
description: "KR-160-class heavy 6R arm, spherical wrist (illustrative data)"  # free text
source: "rki project: values of the KUKA KR 160 class, not manufacturer data"  # provenance
gravity: [0.0, 0.0, -9.81]    # [m/s^2] in frame 0
joints:                       # joint n carries link n (DH frame n)
  - name: a1                  # base rotation
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_1 = q_1 + offset [deg]
    d: 0.675                  # d_1 [m] shoulder height
    a: 0.35                   # a_1 [m] shoulder offset
    alpha_deg: -90.0          # alpha_1 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-185.0, 185.0]   # [deg]
      velocity: 105.0             # [deg/s]
      effort: 8000.0              # [N m]
    link:
      mass: 400.0                 # [kg] rotating column
      com: [-0.15, 0.2, 0.0]      # [m] in frame 1 (y_1 points down)
      inertia: [30.0, 35.0, 30.0, 0.0, 0.0, 0.0]  # [kg m^2] box estimate
    actuator:
      motor_inertia: 2.5e-3       # J_m [kg m^2]
      gear_ratio: -160.0          # G [-]
  - name: a2                  # shoulder
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_2 = q_2 + offset [deg]
    d: 0.0                    # d_2 [m]
    a: 1.25                   # a_2 [m] upper arm
    alpha_deg: 0.0            # alpha_2 [deg]
    offset: -90.0             # [deg] q_2 = 0: upper arm vertical
    home: 0.0                 # [deg]
    limits:
      position: [-50.0, 95.0]     # [deg] positive tilts forward
      velocity: 101.0             # [deg/s]
      effort: 9000.0              # [N m]
    link:
      mass: 200.0                 # [kg]
      com: [-0.6, 0.0, 0.1]       # [m] in frame 2 (frame 2 is at the elbow)
      inertia: [4.0, 28.0, 28.0, 0.0, 0.0, 0.0]  # [kg m^2] rod 1.25 m, r 0.2 m
    actuator:
      motor_inertia: 2.5e-3       # J_m [kg m^2]
      gear_ratio: 180.0           # G [-]
  - name: a3                  # elbow
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_3 = q_3 [deg]
    d: 0.0                    # d_3 [m]
    a: -0.055                 # a_3 [m] elbow offset
    alpha_deg: -90.0          # alpha_3 [deg]
    offset: 0.0               # [deg] q_3 = 0: forearm perpendicular to upper arm
    home: 0.0                 # [deg]
    limits:
      position: [-120.0, 155.0]   # [deg]
      velocity: 107.0             # [deg/s]
      effort: 4500.0              # [N m]
    link:
      mass: 150.0                 # [kg] forearm with wrist motors
      com: [0.0, 0.0, 0.35]       # [m] in frame 3 (z_3 along the forearm)
      inertia: [16.0, 16.0, 1.7, 0.0, 0.0, 0.0]  # [kg m^2] rod 1.1 m
    actuator:
      motor_inertia: 1.2e-3       # J_m [kg m^2]
      gear_ratio: 150.0           # G [-]
  - name: a4                  # wrist roll
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_4 = q_4 [deg]
    d: 1.1                    # d_4 [m] forearm length
    a: 0.0                    # a_4 [m]
    alpha_deg: 90.0           # alpha_4 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-350.0, 350.0]   # [deg]
      velocity: 136.0             # [deg/s]
      effort: 900.0               # [N m]
    link:
      mass: 50.0                  # [kg]
      com: [0.0, -0.25, 0.0]      # [m] in frame 4 (y_4 along the forearm)
      inertia: [1.2, 0.5, 1.2, 0.0, 0.0, 0.0]  # [kg m^2]
    actuator:
      motor_inertia: 3.0e-4       # J_m [kg m^2]
      gear_ratio: 120.0           # G [-]
  - name: a5                  # wrist pitch
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_5 = q_5 [deg]
    d: 0.0                    # d_5 [m]
    a: 0.0                    # a_5 [m]
    alpha_deg: -90.0          # alpha_5 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg] (q_5 = 0 is the wrist singularity)
    limits:
      position: [-122.5, 122.5]   # [deg]
      velocity: 129.0             # [deg/s]
      effort: 800.0               # [N m]
    link:
      mass: 20.0                  # [kg]
      com: [0.0, 0.0, 0.05]       # [m] in frame 5
      inertia: [0.2, 0.2, 0.15, 0.0, 0.0, 0.0]  # [kg m^2]
    actuator:
      motor_inertia: 3.0e-4       # J_m [kg m^2]
      gear_ratio: 110.0           # G [-]
  - name: a6                  # flange roll
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_6 = q_6 [deg]
    d: 0.215                  # d_6 [m] wrist centre to flange
    a: 0.0                    # a_6 [m]
    alpha_deg: 0.0            # alpha_6 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-350.0, 350.0]   # [deg]
      velocity: 206.0             # [deg/s]
      effort: 450.0               # [N m]
    link:
      mass: 5.0                   # [kg] flange
      com: [0.0, 0.0, -0.02]      # [m] in frame 6
      inertia: [0.02, 0.02, 0.03, 0.0, 0.0, 0.0]  # [kg m^2]
    actuator:
      motor_inertia: 1.5e-4       # J_m [kg m^2]
      gear_ratio: 70.0            # G [-]
