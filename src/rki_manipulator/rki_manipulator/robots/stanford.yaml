# Stanford (Scheinman) arm, standard DH (Lecture 3.2 shows it as the example
# of a robot with a translational joint). Joint 3 is prismatic.
# Kinematics: Stanford AIM-177, Fig. 2.3, as in P. Corke, Robotics Toolbox,
# mdl_stanford. Joint limits: Dobrotin & Scheinman, IJCAI 1973 (via Corke);
# the prismatic stroke 12 in .. 50 in is Corke's estimate.
# Dynamics: R. P. Paul, "Robot Manipulators", MIT Press 1981, Tables 6.5/6.6,
# as in mdl_stanford. The centre-of-mass column there is not in metres
# (link 3: -6.447, link 6: 1.554); it is read as cm and converted to m here.
# That reading is this project's assumption: treat the COMs as approximate.
# motor_inertia is the reflected armature inertia, so the
# gear ratio is 1 (not published). Velocity and effort limits are assumed.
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
name: stanford                # robot identifier = file name
description: "Stanford arm, RRPRRR, spherical wrist"   # free text
source: "Corke mdl_stanford (AIM-177; Paul 1981 Tab. 6.5/6.6, COM cm->m); velocity/effort assumed"  # provenance
gravity: [0.0, 0.0, -9.81]    # [m/s^2] in frame 0
joints:                       # joint n carries link n (DH frame n)
  - name: j1                  # base rotation
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_1 = q_1 + offset [deg]
    d: 0.412                  # d_1 [m]
    a: 0.0                    # a_1 [m]
    alpha_deg: -90.0          # alpha_1 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-170.0, 170.0]   # [deg]
      velocity: 90.0              # [deg/s] assumed
      effort: 100.0               # [N m] assumed
    link:
      mass: 9.29                  # [kg]
      com: [0.0, 0.000175, -0.001105]  # [m] in frame 1 (Paul: 0, 0.0175, -0.1105 cm)
      inertia: [0.276, 0.255, 0.071, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 0.953        # reflected armature inertia [kg m^2]
      gear_ratio: 1.0             # G [-] (not published)
  - name: j2                  # shoulder
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_2 = q_2 [deg]
    d: 0.154                  # d_2 [m]
    a: 0.0                    # a_2 [m]
    alpha_deg: 90.0           # alpha_2 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-170.0, 170.0]   # [deg]
      velocity: 90.0              # [deg/s] assumed
      effort: 100.0               # [N m] assumed
    link:
      mass: 5.01                  # [kg]
      com: [0.0, -0.01054, 0.0]   # [m] in frame 2 (Paul: -1.054 cm)
      inertia: [0.108, 0.018, 0.100, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 2.193        # reflected armature inertia [kg m^2]
      gear_ratio: 1.0             # G [-] (not published)
  - name: j3                  # boom (translational)
    type: prismatic           # revolute | prismatic
    phi_deg: -90.0            # phi_3 [deg], constant for a prismatic joint
    d: q                      # d_3 = q_3 + offset [m]
    a: 0.0                    # a_3 [m]
    alpha_deg: 0.0            # alpha_3 [deg]
    offset: 0.0               # [m]
    home: 0.3048              # [m] (lower end of the stroke)
    limits:
      position: [0.3048, 1.27]    # [m] 12 in .. 50 in
      velocity: 0.5               # [m/s] assumed
      effort: 500.0               # [N] assumed
    link:
      mass: 4.25                  # [kg]
      com: [0.0, 0.0, -0.06447]   # [m] in frame 3 (Paul: -6.447 cm)
      inertia: [2.51, 2.51, 0.006, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 0.782        # reflected armature inertia [kg] (prismatic)
      gear_ratio: 1.0             # G [-] (not published)
  - name: j4                  # wrist roll
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_4 = q_4 [deg]
    d: 0.0                    # d_4 [m]
    a: 0.0                    # a_4 [m]
    alpha_deg: -90.0          # alpha_4 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-170.0, 170.0]   # [deg]
      velocity: 180.0             # [deg/s] assumed
      effort: 20.0                # [N m] assumed
    link:
      mass: 1.08                  # [kg]
      com: [0.0, 0.00092, -0.00054]   # [m] in frame 4 (Paul: 0.092, -0.054 cm)
      inertia: [0.002, 0.001, 0.001, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 0.106        # reflected armature inertia [kg m^2]
      gear_ratio: 1.0             # G [-] (not published)
  - name: j5                  # wrist pitch
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_5 = q_5 [deg]
    d: 0.0                    # d_5 [m]
    a: 0.0                    # a_5 [m]
    alpha_deg: 90.0           # alpha_5 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-90.0, 90.0]     # [deg]
      velocity: 180.0             # [deg/s] assumed
      effort: 20.0                # [N m] assumed
    link:
      mass: 0.63                  # [kg]
      com: [0.0, 0.00566, 0.00003]    # [m] in frame 5 (Paul: 0.566, 0.003 cm)
      inertia: [0.003, 0.0004, 0.0, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 0.097        # reflected armature inertia [kg m^2]
      gear_ratio: 1.0             # G [-] (not published)
  - name: j6                  # flange roll
    type: revolute            # revolute | prismatic
    phi_deg: q                # phi_6 = q_6 [deg]
    d: 0.263                  # d_6 [m] (flange)
    a: 0.0                    # a_6 [m]
    alpha_deg: 0.0            # alpha_6 [deg]
    offset: 0.0               # [deg]
    home: 0.0                 # [deg]
    limits:
      position: [-170.0, 170.0]   # [deg]
      velocity: 180.0             # [deg/s] assumed
      effort: 20.0                # [N m] assumed
    link:
      mass: 0.51                  # [kg]
      com: [0.0, 0.0, 0.01554]    # [m] in frame 6 (Paul: 1.554 cm)
      inertia: [0.013, 0.013, 0.0003, 0.0, 0.0, 0.0]  # [kg m^2] about COM
    actuator:
      motor_inertia: 0.020        # reflected armature inertia [kg m^2]
      gear_ratio: 1.0             # G [-] (not published)
