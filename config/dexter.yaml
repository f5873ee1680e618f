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

# Transmissions (the `cable` model of the driver; `rigid` ignores this section).
# Spong's elastic joints with the cable coupling: theta = k (C q + delta), theta the
# motor shaft angle, k = encoders.reduction_ratio, q the link angle, delta the stretch;
# the encoders read theta and the driver reports q_enc = C^-1 theta / k. The seed gives
# no transmission data: every value below is an assumption, with its reason.
#  drive: gear (motor and gearbox on the axis: J0, J1) or cable (DC motor on link 1,
#    steel cables over pulleys: J2..J7), seed 001.
#  stiffness_nm_per_rad K, joint side (per rad of phi - C q, phi = theta / k).
#    Gear: order of a strain-wave or planetary reducer of this size, 1e4..1e5 N m/rad;
#    J1's is held at 2e4 because its link inertia falls to 0.11 kg m^2 (arm stretched
#    along its axis), which keeps its mode near 110 Hz.
#    Cable: a pretensioned pull-pull loop, K = 2 (E A / L) r^2, steel rope 7x19 with
#    E A = 0.5 (pi d^2 / 4) 100 GPa (fill factor 0.5, rope modulus 100 GPa), cable
#    length L from the motors on link 1, pulley radius r (per-joint comment: d, r, L).
#    The wrist (J5..J7) is as stiff as its pulleys allow: through the coupling J7 sees
#    1/(1/K6 + 1/K7), and the 2 kg payload 100 mm off its axis must not turn it by more
#    than a few mrad.
#    Sag of the 2 kg payload with the arm stretched horizontally (q = [0, 90, 0, 0, 0,
#    0, 0, 0] deg: pitch axes J2, J4, J6 horizontal, payload above the J7 axis):
#    J (C^T K C)^-1 J^T F = (-0.67, -0.07, -1.71) mm, |dx| = 1.83 mm; expected in the
#    simulation within 1.5..2.5 mm (the payload's gravity stiffness on the wrist rolls
#    adds 2 % to the first-order figure). Links and payload together: 4.8 mm.
#    Highest mode (a wrist mode of the links alone, at poses where J5..J7 counter-rotate
#    with little inertia): 180 Hz, h w = 1.12 at 1 kHz (symplectic Euler is stable
#    below 2). The coupled modes at home span 9.5..92 Hz (h w <= 0.58); the tip rings
#    at the lowest ones, near 10 Hz, after a stop.
#  damping_nm_s_per_rad D: damping ratio 0.05 of each transmission's mode at home
#    (link against motor, reduced inertia), typical of steel cables over pulleys.
#  motor_inertia_kgm2 J_m (rotor + first gear stage, at the motor shaft): the order of
#    brushed DC motors able to give max_effort_nm / k, about 50-60 mm (J0..J2), 35-40
#    mm (J3, J4) and 25-30 mm (J5..J7). Reflected, k^2 J_m = [0.82 0.46 0.25 0.06
#    0.077 0.0115 0.015 0.0138] kg m^2: what the servo, which closes on the motors,
#    meets at high frequency (the gains below are designed against it).
#  motor_coulomb_nm tau_cm and motor_viscous_nm_s_per_rad b_m at the motor shaft:
#    no-load losses of such motors with their gearheads: Coulomb about 1 % of the
#    peak torque max_effort_nm / k, viscous 1e-6..5e-6 N m s/rad (reflected to the
#    joint: k tau_cm and k^2 b_m). The servo's integral removes them at rest; small
#    vibrations do not break them loose, so the links ring against stuck motors.
#  link_coulomb_nm Fc and dahl_stiffness_nm_per_rad sigma: Dahl friction of the joint
#    bearings and idler pulleys (seed 004: transmissions bring dead zones, friction and
#    elasticity). Fc sets the repeatability: the link rests anywhere in the band
#    (C^T K C)^-1 Fc around the spring's equilibrium. Calibrated at home, where a
#    newton-metre at each joint moves the tip by [0.02 0.03 0.07 0.12 0.24 0.32 0.62
#    0.75] mm, so that the band spans +-0.54 mm (spec +-1 mm; a 20-approach spread of
#    0.2..1.0 mm). sigma = K / 20: the presliding spring adds at most
#    sqrt(1 + 1/20) - 1 = 2.5 % to a ringing frequency.
transmission:
  joints:
    J0: {drive: gear,  stiffness_nm_per_rad: 40000.0, damping_nm_s_per_rad: 17.0, motor_inertia_kgm2: 3.2e-5, motor_viscous_nm_s_per_rad: 5.0e-6, motor_coulomb_nm: 0.010, link_coulomb_nm: 3.5,  dahl_stiffness_nm_per_rad: 2000.0}
    J1: {drive: gear,  stiffness_nm_per_rad: 20000.0, damping_nm_s_per_rad: 8.4,  motor_inertia_kgm2: 1.8e-5, motor_viscous_nm_s_per_rad: 5.0e-6, motor_coulomb_nm: 0.008, link_coulomb_nm: 3.5,  dahl_stiffness_nm_per_rad: 1000.0}
    J2: {drive: cable, stiffness_nm_per_rad: 5000.0,  damping_nm_s_per_rad: 3.1,  motor_inertia_kgm2: 2.5e-5, motor_viscous_nm_s_per_rad: 5.0e-6, motor_coulomb_nm: 0.006, link_coulomb_nm: 1.7,  dahl_stiffness_nm_per_rad: 250.0}   # d 3 mm, r 50 mm, L 0.35 m
    J3: {drive: cable, stiffness_nm_per_rad: 1000.0,  damping_nm_s_per_rad: 0.49, motor_inertia_kgm2: 6.0e-6, motor_viscous_nm_s_per_rad: 2.0e-6, motor_coulomb_nm: 0.004, link_coulomb_nm: 0.8,  dahl_stiffness_nm_per_rad: 50.0}    # d 2 mm, r 35 mm, L 0.4 m
    J4: {drive: cable, stiffness_nm_per_rad: 1000.0,  damping_nm_s_per_rad: 0.70, motor_inertia_kgm2: 1.2e-5, motor_viscous_nm_s_per_rad: 2.0e-6, motor_coulomb_nm: 0.003, link_coulomb_nm: 0.7,  dahl_stiffness_nm_per_rad: 50.0}    # d 2.5 mm, r 40 mm, L 0.8 m
    J5: {drive: cable, stiffness_nm_per_rad: 300.0,   damping_nm_s_per_rad: 0.079, motor_inertia_kgm2: 1.8e-6, motor_viscous_nm_s_per_rad: 1.0e-6, motor_coulomb_nm: 0.002, link_coulomb_nm: 0.3,  dahl_stiffness_nm_per_rad: 15.0}   # d 2 mm, r 30 mm, L 0.9 m
    J6: {drive: cable, stiffness_nm_per_rad: 300.0,   damping_nm_s_per_rad: 0.12, motor_inertia_kgm2: 6.0e-6, motor_viscous_nm_s_per_rad: 1.0e-6, motor_coulomb_nm: 0.001, link_coulomb_nm: 0.2,  dahl_stiffness_nm_per_rad: 15.0}    # d 2 mm, r 32 mm, L 1.1 m
    J7: {drive: cable, stiffness_nm_per_rad: 300.0,   damping_nm_s_per_rad: 0.092, motor_inertia_kgm2: 5.5e-6, motor_viscous_nm_s_per_rad: 1.0e-6, motor_coulomb_nm: 0.001, link_coulomb_nm: 0.15, dahl_stiffness_nm_per_rad: 15.0}   # d 2 mm, r 33 mm, L 1.15 m
  # Which idlers each cable wraps on its way from link 1: the entries +1 of C (an open
  # loop over an idler of the same radius as its joint pulley; -1 would be a figure of
  # eight). Assumed: idlers on the pitch joints J2, J4, J6 (axes across the arm); the
  # cables pass the roll joints J1, J3, J5 along their axes (hollow shafts), where a
  # rotation only twists the pair and leaves the lengths unchanged to first order.
  # Hence C^-1 has -1 under J2 on J3 and J4 and under J4 on J5 and J6, under J6 on J7:
  # turning the J2 motor alone turns J2, and J3 and J4 back by the same angle.
  routing:
    J3: {J2: 1}
    J4: {J2: 1}
    J5: {J2: 1, J4: 1}
    J6: {J2: 1, J4: 1}
    J7: {J2: 1, J4: 1, J6: 1}
  # Servo gains of the cable model. Its PID closes on the motor encoders, so it drives
  # the rotors and, through the cables, the links: the gains of driver.pid (designed
  # for rigid links) leave the motor stiction of the wrist unbroken for seconds (stick-
  # slip, encoders off by up to 140 arcsec) and damp the cable modes into a blur. Same
  # rule as driver.pid, a triple pole p on the inertia B moved at low frequency, link +
  # rotors at home: B = M_jj(home) + (C^T k^2 J_m C)_jj; Kp = 3 p^2 B, Kd = 3 p B,
  # Ki = p^3 B, setpoint weight 0.5, integral limits as driver.pid. p is the smaller of
  # 3x the rigid design pole and the pole at which h Kd (payload scale included) reaches
  # 0.8 B_hf, B_hf = 1 / (C^-1 (k^2 J_m)^-1 C^-T)_jj the least rotor inertia the joint's
  # servo can meet. The cable servo loop, in its first form (a prototype
  # since merged into the driver core), stayed stable at 2.5x these gains, with and without payload.
  pid:
    J0: {kp_nm_per_rad: 14776.0, ki_nm_per_rad_s: 132990.0, kd_nm_s_per_rad: 547.3, setpoint_weight: 0.5, integral_limit_nm: 100.0}  # p 27, B 6.756
    J1: {kp_nm_per_rad: 13328.0, ki_nm_per_rad_s: 208810.0, kd_nm_s_per_rad: 283.6, setpoint_weight: 0.5, integral_limit_nm: 100.0}  # p 47, B 2.011
    J2: {kp_nm_per_rad: 5997.7,  ki_nm_per_rad_s: 75970.0,  kd_nm_s_per_rad: 157.8, setpoint_weight: 0.5, integral_limit_nm: 50.0}   # p 38, B 1.385
    J3: {kp_nm_per_rad: 2417.9,  ki_nm_per_rad_s: 72536.0,  kd_nm_s_per_rad: 26.87, setpoint_weight: 0.5, integral_limit_nm: 30.0}   # p 90, B 0.0995
    J4: {kp_nm_per_rad: 1421.6,  ki_nm_per_rad_s: 21323.0,  kd_nm_s_per_rad: 31.59, setpoint_weight: 0.5, integral_limit_nm: 15.0}   # p 45, B 0.234
    J5: {kp_nm_per_rad: 340.2,   ki_nm_per_rad_s: 10206.0,  kd_nm_s_per_rad: 3.78,  setpoint_weight: 0.5, integral_limit_nm: 10.0}   # p 90, B 0.014
    J6: {kp_nm_per_rad: 305.76,  ki_nm_per_rad_s: 5707.5,   kd_nm_s_per_rad: 5.46,  setpoint_weight: 0.5, integral_limit_nm: 5.0}    # p 56, B 0.0325
    J7: {kp_nm_per_rad: 124.61,  ki_nm_per_rad_s: 2035.3,   kd_nm_s_per_rad: 2.543, setpoint_weight: 0.5, integral_limit_nm: 5.0}    # p 49, B 0.0173
  # With the payload: B with / B without it, per joint (as driver.payload_gain_scale).
  payload_gain_scale: [1.17, 1.29, 1.24, 1.34, 1.46, 2.05, 1.81, 2.23]
  # Coulomb friction compensation of the motors (dexter_driver/hardware/friction_compensation.py).
  # Without it the PID has a dead band fc / Kp at rest (0.023 deg on J7, 10x the
  # controller's 0.002 deg goal tolerance) that only its integral crosses, at Ki |e|:
  # after a reversal a wrist motor stays stuck about a second 0.003 deg off its goal,
  # longer than the goal time, and the move ABORTs. The servo adds towards each motor's
  # own reference (C q_ref) a torque up to its estimate of that motor's friction,
  # motor_coulomb_fraction times k tau_cm: below 1 so that it never drives a motor by
  # itself (an identification within +-10 % still leaves it under the friction; 0.8
  # also ends every bench_control move, with final errors up to 0.014 mm against
  # 0.011 mm at 0.9). It is faded in over full_at_counts encoder counts of motor error,
  # so that it does not chatter on the last count. 0 switches it off.
  friction_compensation:
    motor_coulomb_fraction: 0.9
    full_at_counts: 2.0
  # Integral boost at standstill (dexter_driver/hardware/pid.py). The compensation
  # above pushes a motor towards its reference; one that overshoots it by a few counts
  # while settling stops there with the friction on the side it came from, and only the
  # integral frees it, crossing the band 2 fc at Ki |e|: at the goal tolerance on J7,
  # 0.1 N m at 0.07 N m/s, about 1.4 s. A soak move (1 of 2,020) ended ABORTED so,
  # J7 stuck 0.0021 deg off for the 2 s goal time. While a joint's reading has not
  # changed for after_s and its error exceeds band_deg (one J7 count is 0.00044 deg),
  # the integral runs 1 + boost times as fast: the stuck loop is open, so this cannot
  # destabilise it, and the first count of motion ends it.
  standstill_integral:
    boost: 4.0
    after_s: 0.02
    band_deg: 0.0005
  # A controlled stop (the stop service, lost commands) fades its deceleration out
  # linearly over this time instead of ending it at the joints' limits: a deceleration
  # that ends at once is a step of acceleration, and the links, carried on in it by the
  # cables, ring back toward where the stop began (0.13 mm at the encoders, 0.42 mm at
  # the true tip, from full speed). A fade lasting one period of the lowest coupled
  # mode (9.5 Hz at home, bench_fidelity) leaves that mode nearly at rest; it runs
  # taper^2 / 24 s of the start velocity per second of braking further (0.4 mm of a
  # 116 mm stop from 455 mm/s). The rigid arm (driver section) has none.
  stop_taper_s: 0.105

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
  command_timeout_s: 0.02          # sim s past a motion's last reference until its watchdog trips (it brakes 1-2 states after its newest command)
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
  max_bisections: 12              # halvings of a sample interval where the IK jumps: still a jump at 1/4096 refuses
  self_motion_sweep_deg: 360.0    # a refused move_arm_c line is followed again sweeping the self-motion each way, deg per line
  goal_restarts: 10               # random restarts of the goal's IK before a Cartesian line (after the warm start and 10 library seeds)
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
