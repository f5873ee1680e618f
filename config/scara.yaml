# SCARA arm of seed 002 (technical project): RRPR, a1 = a2 = 0.5 m.
# Same schema as dexter.yaml; only the kinematic part is needed by the model.
name: scara
base_height_mm: 0.0            # height of DH frame 0 above the ground, mm

joints:                        # DH rows, standard convention A = Rz(theta) Tz(d) Tx(a) Rx(alpha)
  - {name: q1, type: revolute,  a_mm: 500.0, d_mm: 0.0, alpha_deg: 0.0, theta_offset_deg: 0.0, limits_deg: [-170.0, 170.0]}
  - {name: q2, type: revolute,  a_mm: 500.0, d_mm: 0.0, alpha_deg: 0.0, theta_offset_deg: 0.0, limits_deg: [-170.0, 170.0]}
  # prismatic: the joint variable is d; d_mm is a constant offset added to it
  - {name: d3, type: prismatic, a_mm: 0.0,   d_mm: 0.0, alpha_deg: 0.0, theta_offset_deg: 0.0, limits_mm: [0.0, 300.0]}
  - {name: q4, type: revolute,  a_mm: 0.0,   d_mm: 0.0, alpha_deg: 0.0, theta_offset_deg: 0.0, limits_deg: [-180.0, 180.0]}

# Seed 002: T_e^4 flips the end-effector frame (x <-> y, z down).
tool:
  translation_mm: [0.0, 0.0, 0.0]
  rotation_matrix: [[0, 1, 0], [1, 0, 0], [0, 0, -1]]

# Seed 002 places frame 0 at height d0 above the base frame (value not given in the seed).
base:
  translation_mm: [0.0, 0.0, 0.0]
