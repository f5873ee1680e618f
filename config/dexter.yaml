# Dexter arm: 8-DOF cable-actuated anthropomorphic arm (seed 001).
# Units are in every key name. Joint order J0..J7 = DH rows 1..8.
name: dexter

# Standard DH, A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (seed 001 table).
# Joint limits: J0 +-175 deg (the 350 deg workspace), J1..J7 +-120 deg.
joints:
  - {name: J0, type: revolute, a_mm: 0.0,    d_mm: 0.0,   alpha_deg: 90.0,  limits_deg: [-175.0, 175.0]}
  - {name: J1, type: revolute, a_mm: 144.0,  d_mm: 450.0, alpha_deg: -90.0, limits_deg: [-120.0, 120.0]}
  - {name: J2, type: revolute, a_mm: 0.0,    d_mm: 0.0,   alpha_deg: 90.0,  limits_deg: [-120.0, 120.0]}
  - {name: J3, type: revolute, a_mm: -100.0, d_mm: 350.0, alpha_deg: -90.0, limits_deg: [-120.0, 120.0]}
  - {name: J4, type: revolute, a_mm: 0.0,    d_mm: 0.0,   alpha_deg: 90.0,  limits_deg: [-120.0, 120.0]}
  - {name: J5, type: revolute, a_mm: -24.0,  d_mm: 250.0, alpha_deg: -90.0, limits_deg: [-120.0, 120.0]}
  - {name: J6, type: revolute, a_mm: 0.0,    d_mm: 0.0,   alpha_deg: 90.0,  limits_deg: [-120.0, 120.0]}
  - {name: J7, type: revolute, a_mm: 100.0,  d_mm: 0.0,   alpha_deg: 0.0,   limits_deg: [-120.0, 120.0]}

# Elbow angle: shoulder, elbow and wrist are the origins of DH frames 2, 4, 6.
elbow: {shoulder_frame: 2, elbow_frame: 4, wrist_frame: 6}

# Home pose, degrees. q = 0 is the stretched (singular) arm; this pose bends
# J2, J4 and J6 so that the arm is far from singularities (manipulability
# 0.26 m^3/rad^3, elbow 170 mm off the shoulder-wrist line) and from every
# limit. End effector at (529.0, -581.5, 0.0) mm, ZYZ (75, 90, 90) deg,
# elbow angle 90 deg.
home: [0.0, 0.0, 60.0, 0.0, 60.0, 0.0, 45.0, 0.0]

limits:
  max_velocity: [25.0, 25.0, 35.0, 35.0, 45.0, 45.0, 60.0, 60.0]       # deg/s
  max_acceleration: [50.0, 50.0, 70.0, 70.0, 90.0, 90.0, 120.0, 120.0] # deg/s^2
  max_effort_nm: [150.0, 120.0, 60.0, 40.0, 20.0, 15.0, 6.0, 6.0]       # N m, motor torque at the joint
  max_cartesian_speed_m_s: 0.2       # m/s at velocity ratio 1.0 (seed 001)
  max_angular_speed_deg_s: 45.0      # deg/s of end-effector rotation at velocity ratio 1.0

# Encoders: q = theta * 360 / (R k) (seed 001). theta in counts, q in degrees.
encoders:
  resolution_counts_per_turn: [16384, 16384, 16384, 16384, 16384, 16384, 16384, 16384]  # R
  reduction_ratio: [160.0, 160.0, 100.0, 100.0, 80.0, 80.0, 50.0, 50.0]                    # k

# Mass properties. 40 kg in all: base 6 kg, link 1 (trunk, carries the motors
# of J2..J7) 18 kg, light distal links. Link i moves with joint J(i-1).
# com_mm and inertia_kgm2 [ixx, iyy, izz, ixy, ixz, iyz] are expressed in DH frame i.
base_mass_kg: 6.0
links:
  - {mass_kg: 18.0, com_mm: [0.0, 0.0, 150.0],    inertia_kgm2: [0.17145, 0.17145, 0.0729, 0.0, 0.0, 0.0], radius_mm: 90.0}
  - {mass_kg: 7.0,  com_mm: [-126.5, 170.5, 0.0], inertia_kgm2: [0.1624, 0.02067, 0.17047, 0.02083, 0.0, 0.0], radius_mm: 60.0}
  - {mass_kg: 1.5,  com_mm: [0.0, 0.0, 0.0],      inertia_kgm2: [0.0015, 0.0015, 0.0015, 0.0, 0.0, 0.0], radius_mm: 50.0}
  - {mass_kg: 3.5,  com_mm: [88.9, 136.1, 0.0],   inertia_kgm2: [0.04899, 0.00605, 0.05066, -0.00529, 0.0, 0.0], radius_mm: 50.0}
  - {mass_kg: 1.0,  com_mm: [0.0, 0.0, 0.0],      inertia_kgm2: [0.00064, 0.00064, 0.00064, 0.0, 0.0, 0.0], radius_mm: 40.0}
  - {mass_kg: 1.5,  com_mm: [22.9, 114.1, 0.0],   inertia_kgm2: [0.00965, 0.00117, 0.00962, -0.00018, 0.0, 0.0], radius_mm: 40.0}
  - {mass_kg: 0.5,  com_mm: [0.0, 0.0, 0.0],      inertia_kgm2: [0.00018, 0.00018, 0.00018, 0.0, 0.0, 0.0], radius_mm: 30.0}
  - {mass_kg: 1.0,  com_mm: [-50.0, 0.0, 0.0],    inertia_kgm2: [0.00045, 0.00106, 0.00106, 0.0, 0.0, 0.0], radius_mm: 30.0}

# Optional payload at the end effector (driver parameter `payload`, off by default).
payload:
  mass_kg: 2.0
  com_mm: [0.0, 0.0, 50.0]          # in the end-effector frame
  radius_mm: 40.0

# Gravity along -z of the world (base z axis up), m/s^2: the simulation and the controller's model.
gravity_m_s2: 9.81

# Where DH frame 0 sits above the simulated floor (the arm reaches 1050 mm in every direction).
mount_height_mm: 1200.0

# Driver (the simulated controller box). Gains: a triple closed-loop pole at
# p rad/s for a design inertia B (kg m^2): Kp = 3 p^2 B, Kd = 3 p B, Ki = p^3 B,
# setpoint weight 0.5 (0.5 % overshoot on a step). B was chosen inside each
# joint's inertia range over the workspace (with and without payload) so the
# loop stays stable for inertias up to 9x the design value.
driver:
  control_rate_hz: 1000.0          # physics step + PID, Hz (up to 3000)
  state_rate_hz: 250.0             # joint_states / ee_pose publish rate, Hz (of sim time)
  command_timeout_s: 0.02          # sim s past the last reference before holding
  tf_rate_hz: 50.0                 # /tf of the link frames, Hz of sim time (state_rate_hz / a whole number)
  trajectory_start_tolerance_deg: 1.0  # FollowJointTrajectory: first point at time 0 this close to the measured state, deg
  velocity_filter_cutoff_hz: 150.0 # encoder velocity low-pass, Hz
  # With the payload on, every gain of a joint is multiplied by this factor:
  # the ratio of its inertia at home with and without the 2 kg payload, which
  # keeps the closed-loop poles where they were designed.
  payload_gain_scale: [1.2, 1.4, 1.35, 1.85, 1.9, 6.9, 8.1, 6.9]
  pid:                             # per joint: design p [rad/s], B [kg m^2]
    J0: {kp_nm_per_rad: 2178.0, ki_nm_per_rad_s: 7986.0,  kd_nm_s_per_rad: 198.0, setpoint_weight: 0.5, integral_limit_nm: 100.0}  # p 11, B 6.0
    J1: {kp_nm_per_rad: 1800.0, ki_nm_per_rad_s: 12000.0, kd_nm_s_per_rad: 90.0,  setpoint_weight: 0.5, integral_limit_nm: 100.0}  # p 20, B 1.5
    J2: {kp_nm_per_rad: 972.0,  ki_nm_per_rad_s: 5832.0,  kd_nm_s_per_rad: 54.0,  setpoint_weight: 0.5, integral_limit_nm: 50.0}   # p 18, B 1.0
    J3: {kp_nm_per_rad: 270.0,  ki_nm_per_rad_s: 2700.0,  kd_nm_s_per_rad: 9.0,   setpoint_weight: 0.5, integral_limit_nm: 30.0}   # p 30, B 0.1
    J4: {kp_nm_per_rad: 281.25, ki_nm_per_rad_s: 2343.75, kd_nm_s_per_rad: 11.25, setpoint_weight: 0.5, integral_limit_nm: 15.0}   # p 25, B 0.15
    J5: {kp_nm_per_rad: 13.5,   ki_nm_per_rad_s: 135.0,   kd_nm_s_per_rad: 0.45,  setpoint_weight: 0.5, integral_limit_nm: 10.0}   # p 30, B 0.005
    J6: {kp_nm_per_rad: 16.2,   ki_nm_per_rad_s: 162.0,   kd_nm_s_per_rad: 0.54,  setpoint_weight: 0.5, integral_limit_nm: 5.0}    # p 30, B 0.006
    J7: {kp_nm_per_rad: 16.2,   ki_nm_per_rad_s: 162.0,   kd_nm_s_per_rad: 0.54,  setpoint_weight: 0.5, integral_limit_nm: 5.0}    # p 30, B 0.006

# Planner.
planner:
  default_profile: trapezoidal    # joint time law when a request names none: trapezoidal | quintic
  sample_rate_hz: 100.0           # trajectory samples and IK along Cartesian paths, Hz
  max_joint_step_deg: 3.0         # largest joint change between two IK samples of a Cartesian path, deg
  final_position_tolerance_mm: 0.01      # planned final configuration of a Cartesian move: position, mm
  final_orientation_tolerance_deg: 0.001 # ... orientation, deg
  final_elbow_tolerance_deg: 0.01        # ... elbow angle, deg

# Controller (trajectory tracking). Constraints per joint, in the manner of
# joint_trajectory_controller: goal tolerance of joint moves, largest tracking
# error during a motion (more aborts), velocity below which the arm is settled.
controller:
  rate_hz: 250.0                  # one command per joint_states sample, Hz
  horizon_samples: 10             # samples per joint_command (10 x 4 ms rides a 40 ms stall)
  mode: pd_gravity                # pd_gravity | computed_torque | pid_only
  cartesian_gain_1_s: 20.0        # operational-space correction: velocity gain K, 1/s
  cartesian_position_gain: 2.0    # ... and position gain k_p (dimensionless); both 0 = off
  goal_time_tolerance_s: 2.0      # time after the planned end to meet the goal, s
  settle_time_s: 0.1              # the goal tolerance must hold this long without a break, s
  cartesian_goal_mm: 0.02         # Cartesian moves: goal tolerance of the measured position, mm
  cartesian_goal_deg: 0.005       # ... of the measured orientation, deg
  elbow_goal_deg: 0.05            # ... of the measured elbow angle, deg
  status_period_s: 0.1            # EXECUTING reports on motion_status, s of sim time
  feedback_period_s: 0.02         # ... of followed trajectories: the FollowJointTrajectory feedback, s (50 Hz)
  constraints:
    J0: {goal_deg: 0.002, trajectory_deg: 2.0, stopped_velocity_deg_s: 0.5}
    J1: {goal_deg: 0.002, trajectory_deg: 2.0, stopped_velocity_deg_s: 0.5}
    J2: {goal_deg: 0.002, trajectory_deg: 2.0, stopped_velocity_deg_s: 0.5}
    J3: {goal_deg: 0.002, trajectory_deg: 2.0, stopped_velocity_deg_s: 0.5}
    J4: {goal_deg: 0.002, trajectory_deg: 2.0, stopped_velocity_deg_s: 0.5}
    J5: {goal_deg: 0.002, trajectory_deg: 2.0, stopped_velocity_deg_s: 0.5}
    J6: {goal_deg: 0.002, trajectory_deg: 2.0, stopped_velocity_deg_s: 0.5}
    J7: {goal_deg: 0.002, trajectory_deg: 2.0, stopped_velocity_deg_s: 0.5}
