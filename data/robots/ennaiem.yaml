# Ennaiem et al. planar 4-cable, 3-DOF (1R2T) rehabilitation robot: the optimal design I*.
#
# Source: F. Ennaiem, A. Chaker, M.A. Laribi, J. Sandoval, S. Bennour, A. Mlika, L. Romdhane,
#   S. Zeghloul, "Task-Based Design Approach: Development of a Planar Cable-Driven Parallel Robot for
#   Upper Limb Rehabilitation", Appl. Sci. 11 (2021) 5635 (shared/seeds/001_a385f378b7aa2eaf.txt).
#   - Sec. 2.2, eq. (1): design vector I = [a1,b1,a2,b2,a3,b3,a4,b4,c]; (a_i, b_i) = centre of pulley
#     P_i; the platform is a square of side c.
#   - Table 3: I* = [-0.375, -0.39, 0.375, -0.26, 0.375, 0.18, -0.375, 0.39, 0.1] m.
#   - Table 1: platform mass 0.5 kg, pulley radius R_p = 37 mm, cable radius 0.3 mm,
#     T_min = 0.5 N, T_max = 15 N, alpha_lim = 2 deg.
#   - Eqs. (2)-(4): cable unit vectors n_i leaving the pulleys tangentially.
#   - Eq. (9): collision angle between cable i and the platform side m_i, m1 = -m4 = B1B4,
#     m2 = -m3 = B2B3.
#   - Sec. 4: actuators Dynamixel MX-106T turning the pulleys (cable wound on the actuated pulley).
#
# Frame: the paper's global frame (O, X, Y) (Fig. 3/5): origin at the centre of the fixed frame
# (the bounds of Table 2 are symmetric: |a_i| <= 0.375 m, |b_i| <= 0.385 m), table horizontal.
# Pose (x, y, theta) = position of the platform centre and its rotation Phi about +z.
#
# Derivations (details and checks in docs/robots.md, section "ennaiem"):
#   * Eq. (3) must be read with the acute angle psi_i = atan(|P_ix - B_ix| / |P_iy - B_iy|):
#     the signed atan of eq. (3) is negative for cables 2 and 4 and would point n_2, n_4 away from
#     their pulleys. With the acute psi_i, eqs. (2)-(4) coincide (to 1e-15) with the exact tangent
#     from B_i to a circle of radius R_p when EVERY cable leaves its pulley so that, going from the
#     pulley to the platform, it runs CLOCKWISE about +z: n_i is the direction B_i -> P_i rotated
#     clockwise by theta_i = atan(R_p/L_i) = asin(R_p/|B_i P_i|).  Hence axis: [0, 0, -1] for all
#     four pulleys (the centre P_i lies to the left of the cable when walking from B_i to the pulley).
#   * Corner assignment (platform frame, c = 0.1 m): B1 = (-c/2, +c/2) top-left, B2 = (+c/2, +c/2)
#     top-right, B3 = (+c/2, -c/2) bottom-right, B4 = (-c/2, -c/2) bottom-left.  Eq. (9) checks cable 1
#     against side B1B4 and cable 2 against side B2B3, which only makes sense if those sides are the
#     ones the cables run along: the lower-left cable 1 goes to the upper-left corner and the
#     upper-left cable 4 to the lower-left corner (they cross left of the platform), likewise 2 and 3
#     on the right.  The non-crossed assignment cannot reach Phi > 0 (the task needs -13..+24 deg,
#     Fig. 10); of all 24 corner permutations this one gives by far the largest collision-free,
#     tension-feasible box for Phi in [-13, 24] deg (2.5x the next one, which violates eq. (9)).
#   * Each pulley reference (wrap angle 0) points opposite the range of its tangent points over
#     |x|,|y| <= 0.15 m, Phi in [-15, 25] deg, so the wrap angle stays in about [150, 210] deg.
#
# Assumptions:
#   * b1 = -0.39 m is taken from Table 3 although Table 2 bounds b1 to [-0.385, 0]: the optimum lies
#     5 mm outside its own bound (probably the prototype value, or a rounding); kept as published.
#   * Cable wound directly on the actuated pulley: winch drum radius = R_p = 37 mm, gear ratio 1
#     (the Dynamixel output shaft is taken as the motor shaft; its internal reduction is inside the
#     servo), counts_per_turn = 4096 (MX-106 12-bit output encoder; not stated in the paper).
#   * Inextensible cables (the paper neglects cable mass and elasticity, Sec. 2.2).
#   * Platform inertia: uniform square plate, 0.5 kg, side 0.1 m: Izz = m c^2/6 = 8.33e-4 kg m^2.
#   * Horizontal table: gravity along -z, normal to the plane of motion (no in-plane weight).
#   * Workspace box: contains the task orientation range Phi in [-13, 24] deg (Fig. 10) and is the
#     largest box (5 mm steps, origin inside) where every pose has positive cable tensions with
#     max/min <= T_max/T_min = 30 at zero wrench, and every cable stays >= 2 deg (alpha_lim) outside
#     the platform corner it is attached to.  The hand trajectory itself (Fig. 4) is not tabulated.
name: ennaiem
description: >-
  Ennaiem et al. (2021) planar 4-cable 3-DOF upper-limb rehabilitation robot, optimal design I*
  (Table 3), pulleys of radius 37 mm, square platform of side 0.1 m.
source: >-
  Ennaiem et al., Appl. Sci. 11 (2021) 5635: Tables 1-3, eqs. (1)-(4) and (9), Sec. 4
motion: planar_rigid
gravity: [0, 0, -9.81]
platform:
  mass: 0.5                      # Table 1
  inertia: [4.167e-4, 4.167e-4, 8.333e-4]   # assumed uniform 0.1 m square plate
home_mm_deg: [0, 0, 0]
workspace:
  min_mm_deg: [-25, -125, -13]
  max_mm_deg: [100, 100, 24]
defaults:
  f_min: 0.5                     # Table 1, T_min
  f_max: 15                      # Table 1, T_max
  winch: {drum_radius_mm: 37, gear_ratio: 1, counts_per_turn: 4096}
cables:
  - name: c1                     # pulley P1 (a1, b1), lower left
    exit: {type: pulley, centre_mm: [-375, -390], radius_mm: 37, axis: [0, 0, -1], reference_deg: 320}
    attachment: {type: point, point_mm: [-50, 50]}     # B1, upper-left corner
  - name: c2                     # pulley P2 (a2, b2), lower right
    exit: {type: pulley, centre_mm: [375, -260], radius_mm: 37, axis: [0, 0, -1], reference_deg: 40}
    attachment: {type: point, point_mm: [50, 50]}      # B2, upper-right corner
  - name: c3                     # pulley P3 (a3, b3), upper right
    exit: {type: pulley, centre_mm: [375, 180], radius_mm: 37, axis: [0, 0, -1], reference_deg: 120}
    attachment: {type: point, point_mm: [50, -50]}     # B3, lower-right corner
  - name: c4                     # pulley P4 (a4, b4), upper left
    exit: {type: pulley, centre_mm: [-375, 390], radius_mm: 37, axis: [0, 0, -1], reference_deg: 215}
    attachment: {type: point, point_mm: [-50, -50]}    # B4, lower-left corner
# Device description (docs/robot-format.md "device"; [EN] Sec. 4 and Table 1).
device:
  control_rate: 1000         # not given (Sec. 4, Fig. 12: feed-forward + PID in extended position mode):
                             # assumed 1 kHz, the rate cablekit simulate uses
  brakes: none               # Sec. 4 names the Dynamixel MX-106T servos and a gear reducer, no brakes
  sensors:
    potentiometer: false     # horizontal table, nothing to measure
    emergency_buttons: 1     # not mentioned in the paper: assumed 1 (SAFETY.md needs one)
    pose_source: false       # the Qualisys capture of Sec. 4 evaluates the runs; it does not close the loop
  limits:
    # f_min, f_max: the cables' own (default): T_min = 0.5 N, T_max = 15 N (Table 1)
    max_speed: 0.15          # assumed: about twice the 79 mm/s peak of the ennaiem_figure8 exercise
    max_interaction_force: 80  # none in the paper: the SAFETY.md default
    max_motor_speed: 4.7     # assumed: the MX-106T's no-load speed, 45 rpm at 12 V (Robotis data, not in
                             # the paper); 0.15 m/s needs 0.15 / 0.037 = 4.05 rad/s
    # workspace: the robot's box (default)
  faults:
    encoder_window: 0        # off: inextensible cables hold a torque-mode servo still (the counts do
                             # not vary); the following error rule watches the encoders under control
    following_error_mm: 5    # assumed
    following_error_time: 0.02   # assumed
    drive_lost_cycles: 3     # assumed, as SAFETY.md's heartbeat rule
    slack_time: 0.005        # issue 10 Sec. 4: tension below f_min / 2 for 5 ms
    tension_filter: 0.01     # assumed: 10 ms, the torque ripple of the current loops
    fk_residual_mm: 3        # assumed
    free_run_speed: 4.7      # assumed: position-mode servos do not run free when a cable breaks; the rule
                             # fires only at the no-load speed
    proximity_margin_mm: 2   # unused: no proximity switches (default)
    watchdog_overrun: 0.5    # assumed (default)
  calibration:
    kind: known_home         # the paper gives no calibration step: the platform starts at home (assumed)
