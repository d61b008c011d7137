# Design family of Ennaiem et al. (2021): planar 4-cable 3-DOF robot designed for the figure-eight.
#
# Source: F. Ennaiem et al., "Task-Based Design Approach: Development of a Planar Cable-Driven
#   Parallel Robot for Upper Limb Rehabilitation", Appl. Sci. 11 (2021) 5635.
#   - Eq. (1): design vector I = [a1, b1, a2, b2, a3, b3, a4, b4, c]: (a_i, b_i) centre of pulley
#     P_i, c the side of the square platform.
#   - Table 2: bounds of I (below, in mm).
#   - Table 1: platform mass 0.5 kg, pulley radius 37 mm, T_min 0.5 N, T_max 15 N, alpha_lim 2 deg,
#     beta1 = beta2 = 0.45, beta3 = 0.1, population 100.
#   - Eq. (9): m1 = -m4 = B1B4, m2 = -m3 = B2B3.  Eq. (17): the pulleys lie on the edges of the
#     fixed frame, here the rectangle spanned by the Table 2 bounds (|x| <= 375, |y| <= 385 mm).
# The base robot is the built-in `ennaiem` (I*, corner assignment and pulley senses derived in
# docs/robots.md); c moves the four corners B1 (-c/2, c/2), B2 (c/2, c/2), B3 (c/2, -c/2),
# B4 (-c/2, -c/2), and the platform inertia follows it as a uniform square plate,
# Izz = m c^2 / 6 = (0.5 / 6) c^2 (assumed; the paper gives no inertia). docs/task-design.md.
name: ennaiem
description: >-
  Ennaiem et al. (2021) planar 4-cable robot: pulley centres a1..b4 on the frame edges and the
  platform side c (Table 2), fixed data of Table 1, figure-eight task
source: Ennaiem et al., Appl. Sci. 11 (2021) 5635, eq. (1), Tables 1-2, eqs. (9), (17)
robot: ennaiem
fixed:                                        # Table 1
  - {quantity: platform_mass, value: 0.5}
  - {quantity: exit_radius, value_mm: 37}
  - {quantity: f_min, value: 0.5}
  - {quantity: f_max, value: 15}
parameters:                                   # Table 2
  - {name: a1, bounds_mm: [-375, 0], drives: [{quantity: exit, cable: c1, component: x}]}
  - {name: b1, bounds_mm: [-385, 0], drives: [{quantity: exit, cable: c1, component: y}]}
  - {name: a2, bounds_mm: [0, 375], drives: [{quantity: exit, cable: c2, component: x}]}
  - {name: b2, bounds_mm: [-385, 0], drives: [{quantity: exit, cable: c2, component: y}]}
  - {name: a3, bounds_mm: [0, 375], drives: [{quantity: exit, cable: c3, component: x}]}
  - {name: b3, bounds_mm: [0, 385], drives: [{quantity: exit, cable: c3, component: y}]}
  - {name: a4, bounds_mm: [-375, 0], drives: [{quantity: exit, cable: c4, component: x}]}
  - {name: b4, bounds_mm: [0, 385], drives: [{quantity: exit, cable: c4, component: y}]}
  - name: c
    bounds_mm: [100, 150]
    drives:
      - {quantity: attachment, cable: c1, component: x, scale: -0.5}
      - {quantity: attachment, cable: c1, component: y, scale: 0.5}
      - {quantity: attachment, cable: c2, component: x, scale: 0.5}
      - {quantity: attachment, cable: c2, component: y, scale: 0.5}
      - {quantity: attachment, cable: c3, component: x, scale: 0.5}
      - {quantity: attachment, cable: c3, component: y, scale: -0.5}
      - {quantity: attachment, cable: c4, component: x, scale: -0.5}
      - {quantity: attachment, cable: c4, component: y, scale: -0.5}
      - {quantity: platform_inertia, component: zz, scale: 0.0833333333333333, power: 2}
frame: {min_mm: [-375, -385], max_mm: [375, 385], tolerance_mm: 0.5, mode: project}
collision_edges: {c1: c4, c2: c3, c3: c2, c4: c1}
task:
  exercise: ennaiem_figure8
  alpha_lim_deg: 2
  weights: [0.45, 0.45, 0.1]
  population: 100
  generations: 200
