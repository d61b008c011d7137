# CUBE^2: 6-cable spatial (3R3T) home-rehabilitation device with a triangular-prism frame and a
# double-ring end-effector with six distinct attachment points.
#
# Source: J.F. Rodriguez-Leon, B.D.M. Chaparro-Rico, M. Russo, D. Cafolla, "An Autotuning Cable-Driven
#   Device for Home Rehabilitation", J. Healthcare Eng. 2021, 6680762
#   (shared/seeds/000_82a6ef0f3eb44a70.txt):
#   - Sec. 3, eq. (1): frame eyelets A_i = (r0 cos(2 i pi/3), r0 sin(2 i pi/3), -h) for i = 1..3 and
#     (..., +h) for i = 4..6, frame origin A_0 at the centre of the prism (height 2h).
#   - Sec. 3, eq. (2): EE points B_i = (r_H cos(2 i pi/3), r_H sin(2 i pi/3), -d) for i = 1..3 and
#     (..., +d) for i = 4..6, EE origin B_0; eqs. (4)-(5): l_i = ||R B_i + t - A_i||, i.e. cable i joins
#     A_i to B_i (point attachments, spherical joints, hypothesis (2)).
#   - Table 5: r0 = 375 mm, r_h = 63.5 mm, h = 325 mm, d = 148 mm.
#   - Sec. 4: arm load 37 N applied to the wristband in the FEM; cables of Dyneema (Table 1: E = 1.0e9
#     N/m^2, no diameter); eq. (6) F = tau / (l sin theta); admissible cable tension 10.42 N for the
#     CUBE^2 EE (7.44 N for the original CUBE EE).
#   - Sec. 5: six 12 V DC motors with a 1:150 reducer and encoder, connected to pulleys.
#   - Sec. 7: six critical test poses at the limits along X, Y, Z (values not given).
#
# Angles: 2 i pi / 3 for i = 1..6 gives 120, 240, 360, 480 = 120, 600 = 240, 720 = 0 deg, so A_i and
# A_{i+3} (and B_i, B_{i+3}) share the same azimuth: the six eyelets are the six vertices of the prism
# and every cable lies, at home, in the vertical half-plane of its vertex.
#
# Frame: the paper's fixed frame (origin A_0 at the prism centre, z along the prism axis, up; gravity
# -z).  Pose (x, y, z, roll, pitch, yaw) of B_0; home at the origin (Sec. 6: all exercises start and
# end at the home position; eq. (2) puts B_0 = (x, y, z)).
#
# Consequences of eqs. (1)-(2) as published (docs/robots.md "cube2"):
#   * At home every cable is 358.28 mm long at 29.61 deg above the EE plane.  Section 4 quotes
#     l = 393.76 mm and theta = 37.10 deg for the CUBE^2 EE, which no pose of this geometry matches at
#     home (they would need 314.1 mm horizontal and 237.5 mm vertical offset); Table 5 / eqs. (1)-(2)
#     are used and the Sec. 4 numbers are treated as FEM-model values.
#   * 6 cables for 6 DOF: not fully constrained (IRPM); equilibrium relies on gravity/the limb load.
#     At home every cable lies in a vertical plane through the z axis, so the yaw row of the structure
#     matrix is zero (rank 5): yaw is held only by the geometric (tension) stiffness, like a bifilar
#     pendulum.  Under gravity alone the home pose is balanced (upper cables 1.32 N above the lower).
#
# Assumptions:
#   * Platform mass 0.2 kg (3D-printed ABS EE, not given); the 37 N arm weight of Sec. 4 is an external
#     load, not platform mass.  Inertia of a uniform cylinder r_h x 2d: Ixx = Iyy = m (3 r_h^2 + (2d)^2)
#     / 12 = 1.66e-3, Izz = m r_h^2 / 2 = 4.0e-4 kg m^2.
#   * f_max = 10.42 N ("admissible tension along the cables", Sec. 4); f_min = 0.5 N (assumed, ~5 % of
#     f_max, to keep the cables taut; the tensioners of Sec. 5 serve that purpose).
#   * Cable stiffness: Table 1 gives E = 1.0e9 N/m^2 but no diameter, so EA is not computable; the
#     cables are modelled inextensible (an assumed 1 mm diameter would give EA = 785 N).
#   * Winch: gear ratio 150 (Sec. 5).  Drum radius, encoder resolution and inertia are not given; the
#     values below are ASSUMPTIONS for the motor class Sec. 5 describes (12 V brushed DC gear-motor,
#     1:150, shaft encoder, driven by an L298N at 2 A max from a 12 V / 5 A supply; docs/robots.md
#     "cube2", drive data):
#       - drum_radius 15 mm: a 3D-printed spool on the 6 mm output shaft.  The motor's no-load speed
#         (12 V / k_e = 1050 rad/s, 67 rpm after 1:150; DcMotor defaults) then pays out 105 mm/s of
#         cable, above the ~76 mm/s peak of the cube2_* exercises (a 10 mm spool would give 70 mm/s,
#         too slow for them); at the L298N's 2 A the drum torque eta * 150 * 0.0114 N m/A * 2 A =
#         3.4 eta N m (2.4 N m at eta = 0.7) matches the 2.35-2.47 N m "motor torque" of eq. (6).
#       - counts_per_turn 64: a two-channel Hall encoder of 16 pulses per motor turn read in
#         quadrature (9600 counts per drum turn, 9.8 um of cable per count).
#       - inertia 5e-3 kg m^2 at the drum: a rotor of 2.2e-7 kg m^2 (a ~15 g armature of ~17 mm
#         diameter, 1/2 m r^2) times 150^2, plus the spool (2e-6 kg m^2).  Mechanical time constant
#         J R / (k_t k_e) = 3.7 ms, typical of such small motors.
#   * Workspace box: |x|, |y|, |z| <= 80 mm and roll, pitch, yaw within +-10 deg, well inside the
#     frame (inradius of the base triangle r0/2 = 187.5 mm; cables stay >= 200 mm long).
name: cube2
description: >-
  CUBE^2 (Rodriguez-Leon et al. 2021): 6-cable 6-DOF device, triangular-prism frame r0 = 375 mm,
  height 650 mm, end-effector with two triangular platforms (r_h = 63.5 mm) 296 mm apart, eyelets
  and point attachments of eqs. (1)-(2).
source: >-
  Rodriguez-Leon et al., J. Healthc. Eng. 2021, 6680762: eqs. (1)-(5), Table 5, Sec. 4 (Table 1), Sec. 5
motion: spatial_rigid
gravity: [0, 0, -9.81]
platform:
  mass: 0.2
  inertia: [1.66e-3, 1.66e-3, 4.0e-4]
home_mm_deg: [0, 0, 0, 0, 0, 0]
workspace:
  min_mm_deg: [-80, -80, -80, -10, -10, -10]
  max_mm_deg: [80, 80, 80, 10, 10, 10]
defaults:
  f_min: 0.5
  f_max: 10.42
  winch: {drum_radius_mm: 15, gear_ratio: 150, counts_per_turn: 64, inertia: 5e-3}  # assumed, see above
cables:
  - name: c1                     # i = 1, azimuth 120 deg, lower
    exit: {type: eyelet, point_mm: [-187.5, 324.7595264191645, -325]}
    attachment: {type: point, point_mm: [-31.75, 54.99261314031186, -148]}
  - name: c2                     # i = 2, azimuth 240 deg, lower
    exit: {type: eyelet, point_mm: [-187.5, -324.7595264191645, -325]}
    attachment: {type: point, point_mm: [-31.75, -54.99261314031186, -148]}
  - name: c3                     # i = 3, azimuth 0 deg, lower
    exit: {type: eyelet, point_mm: [375, 0, -325]}
    attachment: {type: point, point_mm: [63.5, 0, -148]}
  - name: c4                     # i = 4, azimuth 480 = 120 deg, upper
    exit: {type: eyelet, point_mm: [-187.5, 324.7595264191645, 325]}
    attachment: {type: point, point_mm: [-31.75, 54.99261314031186, 148]}
  - name: c5                     # i = 5, azimuth 600 = 240 deg, upper
    exit: {type: eyelet, point_mm: [-187.5, -324.7595264191645, 325]}
    attachment: {type: point, point_mm: [-31.75, -54.99261314031186, 148]}
  - name: c6                     # i = 6, azimuth 720 = 0 deg, upper
    exit: {type: eyelet, point_mm: [375, 0, 325]}
    attachment: {type: point, point_mm: [63.5, 0, 148]}
# Device description (docs/robot-format.md "device"; [C2] Sec. 5-6).
device:
  control_rate: 1000         # not given ([C2] Sec. 5: an Arduino Mega runs the PID): assumed 1 kHz, the
                             # rate cablekit simulate uses
  brakes: none               # Sec. 5 lists motors, reducers, encoders and tensioners, no brakes
  sensors:
    potentiometer: false     # none in Sec. 5 (the frame does not tilt)
    emergency_buttons: 1     # Sec. 6: "an emergency button allows the user to stop the system"
    pose_source: true        # Sec. 5-6: C920 webcam and red marker, eqs. (8)-(11)
  limits:
    f_min: 1.5               # assumed: the runtime keeps every cable at 1.5 N or more; the tension it
                             # reads back from the DC motors' currents (1:150 gear, coarse encoders) is
                             # too noisy to tell 0.5 N from slack (the slack rule trips below f_min / 2)
    # f_max: the cables' own (default): 10.42 N (Sec. 4)
    max_speed: 0.09          # assumed: above the ~76 mm/s peak of the cube2_* exercises; 0.09 m/s pays out
                             # at most 0.09 / 0.015 * 150 = 900 rad/s at the motor for a pure translation
    max_interaction_force: 80  # none in the paper (its FEM arm load is 37 N, Sec. 4): the SAFETY.md default
    max_motor_speed: 1050    # the assumed motors' no-load speed 12 V / k_e (see the winch assumptions)
    # workspace: the robot's box (default)
  faults:
    encoder_window: 0        # off: the 1:150 gear-motors stand still at the hold tension; the following
                             # error rule watches the encoders under the PID
    following_error_mm: 10   # assumed: the order of the home errors the paper measures (Table 6, 5.8-10.9 mm)
    following_error_time: 0.05   # assumed
    drive_lost_cycles: 3     # assumed, as SAFETY.md's heartbeat rule
    slack_time: 0.1          # assumed: the tensions come from the motors' currents, which dip for tens of
                             # ms while a DC gear-motor accelerates its drum (5 ms trips in every
                             # exercise but shoulder flexion); a slack cable stays slack
    tension_filter: 0.02     # assumed: the DC motors' currents, PWM-rippled, over 20 ms
    fk_residual_mm: 5        # assumed, half the following error window
    free_run_speed: 1000     # assumed: 95 % of the 1050 rad/s no-load speed, above the 900 rad/s of max_speed
    proximity_margin_mm: 2   # unused: no proximity switches (default)
    watchdog_overrun: 0.5    # assumed (default)
  calibration:
    kind: autotune           # Sec. 6: the camera drives the PID to home, then the encoders are reset
    home_tolerance_mm: 0.5   # issue 10 Sec. 5 (the paper's own repeatability is coarser, Table 6)
    autotune_timeout: 30     # assumed
    pose_noise_mm: 0.2       # assumed: Sec. 6 sees the 70 mm marker as 42.49 px at home (1.65 mm/px); a
                             # contour centroid to ~0.1 px gives ~0.17 mm, rounded up
