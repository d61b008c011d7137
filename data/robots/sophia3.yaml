# Sophia-3: semi-adaptive planar point-mass (2T) rehabilitation robot with 3 reeled cables, two fixed
# upper pulleys and one lower pulley on a moving block, tilting table (Zanotto thesis ch. 4-5).
#
# Source: D. Zanotto, "Analysis and Development of Cable-Driven Robotic Devices", PhD thesis,
#   University of Padua, 2011 (shared/seeds/002_c38287b1dcd15917.txt):
#   - Sec. 4.1, Table 4.1 (line ~1238): lower base 340 mm (= travel of the lower pulley-block),
#     upper base 900 mm, height 500 mm; Fig. 4.2: trapezoidal layout, the block tracks the x of the EE
#     keeping the lower cable orthogonal to the guide (Sec. 3.2.3, eq. 3.24).
#   - Sec. 4.2: the three cables meet at one point of the grip axis (point mass); table tilt 0-60 deg
#     about a longitudinal axis.
#   - Sec. 4.3.1: upper motors APM SC05D (rated 2.15 N m, J_m = 1.092 kg cm^2) keyed on pulleys of
#     radius r_p = 23 mm -> continuous tension f_max = 94 N; optical encoder 2500 P/R; the pulley axes
#     are orthogonal to the plane of motion.
#   - Sec. 4.4, 4.4.2: lower pulley r_p = 23 mm, APM SA01A (J_m = 0.045 kg cm^2, 2048 P/R) with a 7:1
#     worm gearbox (GSR 25) sized for f_max ~ 94 N; the carriage is aligned with the plane "tangent to
#     the left side of the lower pulley (i.e. the plane that contains the lower cable in nominal
#     conditions)".  (A later redesign replaced the gearbox by a 16 mm screw-drum; see docs.)
#   - Sec. 4.6, 5.6.2: Dyneema cable d0 ~ 0.6 mm, A ~ 0.28 mm^2, E ~ 7000 MPa (empirical).
#   - Sec. 4.6.2, Table 4.3: series extension spring METERSPRINGS T31920 on the lower cable, L0 = 22.1 mm,
#     L1 = 26.46 mm at P1 = 114 N; eq. (4.5): encoder counts 4 * 2048 * k_red per pulley turn.
#   - Sec. 5.6.1, Fig. 5.8, eq. (5.4)-(5.6), (5.19): cables reeled directly on the pulleys (involute);
#     pulley 1 = upper right, pulley 2 = upper left; positive angle = unreeling; the tangent point of
#     pulley 1 is at ra(-sin phi1, cos phi1) from its centre with 0 < phi1 < pi/2 (5.16), i.e. on its
#     upper-left quarter, and the cable runs down-left from it.
#   - Sec. 5.6.3, eq. (5.27): ||PM|| = ra theta_def,3 + L0 + f3/k (spring in series); f_min = 5 N
#     (calibration and minimum-torque rules).  Footnote 6 of Sec. 5.6.1: x parallel to the long side of
#     the table toward the patient's right, y toward the fixed pulley-blocks.
#   - Sec. 5.7: origin of the reference frame at the centroid of the trapezium; f_max = 100 N and
#     f_min = 5 N in the first experiment.
#
# Frame: the thesis base frame of Sec. 5.7: origin at the area centroid of the trapezium (287.63 mm
# above the lower base: H (a + 2b) / (3 (a + b)) with a = 340, b = 900, H = 500 mm), x toward the
# patient's right, y toward the fixed pulleys, z up (the patient sits at the lower base).
#
# Derived geometry (docs/robots.md "sophia3"):
#   * Upper pulley centres at (+-450, 212.37) mm (upper base 900 mm between centres).  From (5.19) the
#     cable of pulley 1 (upper right) runs counter-clockwise about +z from the pulley to the EE:
#     axis +z; by symmetry pulley 2 (upper left): axis -z.  References opposite the tangent range
#     (tangent points at 90..180 deg on pulley 1, 0..90 deg on pulley 2): 315 deg and 225 deg.
#   * Lower pulley: the cable leaves the left (-x) side of the pulley going up (+y), i.e. clockwise
#     about +z: axis -z, tangent point near 180 deg, reference 0 deg.  The pulley centre is on the
#     block; block coordinate s along +x from the lower-base midpoint, travel [-170, 170] mm.  At home
#     the EE is at the origin and s = +23 mm, so the lower cable is vertical (x = s - r_p).
#
# Numbers and assumptions:
#   * f_min = 5 N (Sec. 5.6.3, 4.1); f_max = 94 N for all three cables (continuous rating, Sec. 4.3.1;
#     the lower gearmotor was sized to match; the experiment of Sec. 5.7 used 100 N, the spring of
#     Sec. 4.6.2 was chosen for 120 N).
#   * ea = E A = 7000 MPa * 0.28 mm^2 = 1960 N (Sec. 5.6.2).  The thesis uses the logarithmic-strain law
#     l = l0 exp(f/EA) (5.21); the linear law l0 (1 + f/EA) stretches less, by l0 (e^x - 1 - x),
#     x = f/EA: at f = 94 N 0.117 % of the length (1.17 mm per metre of cable, 2.4 % of the
#     stretch), at 100 N 0.132 % (1.32 mm per metre).
#   * Spring: stiffness P1 / (L1 - L0) = 114 / 4.36 mm = 26 147 N/m (no initial tension, as in eq.
#     4.4-4.6), free length 22.1 mm.
#   * Upper winches: drum = pulley, 23 mm, direct drive, 4 x 2500 = 10000 counts per turn (quadrature,
#     as eq. 4.5 counts 4 x 2048), inertia = motor rotor 1.092e-4 kg m^2 (pulley inertia not given).
#   * Lower winch: drum 23 mm, gear ratio 7 (worm GSR 25), 4 x 2048 = 8192 counts per motor turn,
#     inertia = SA01A rotor reflected to the drum, 4.5e-6 * 7^2 = 2.2e-4 kg m^2 (gearbox not included).
#     This is the configuration the chapter-5 software models (position-controlled lower motor with the
#     series spring).
#   * Upper base 900 mm taken between pulley centres, lower base = block travel (Table 4.1).
#   * Platform (grip) mass 0.5 kg (not given; the thesis uses 0.5 kg for end-effectors in Sec. 2.5.4.4);
#     only matters when the table is tilted.  plane_tilt 0 (adjustable 0-60 deg on the real device).
#   * Workspace box x in [-100, 100] mm, y in [-120, 150] mm: valid (positive tensions with max/min
#     <= 4.9 < f_max/f_min = 18.8 at zero wrench, EE >= 110 mm from every pulley rim, wrap angles in
#     [143, 212] deg) both with the block fixed at its home coordinate (the hull is then the triangle
#     of the three exits) and with the block tracking x (s = x + 23 mm, eq. 3.24; max/min <= 2.7).
#     With the tracking block the usable region is the whole trapezium band near the guide; the box
#     is limited by the fixed-block case.
name: sophia3
description: >-
  Sophia-3 semi-adaptive planar rehabilitation robot (Zanotto thesis ch. 4-5): three Dyneema cables
  reeled on 23 mm pulleys, two fixed upper pulleys 900 mm apart and a lower pulley on a 340 mm linear
  guide 500 mm below, lower cable with a series spring.
source: >-
  Zanotto, PhD thesis, Univ. Padua 2011: Table 4.1, Sec. 4.3-4.6 (Tables 4.3-4.4), Sec. 5.6-5.7,
  eqs. (4.4)-(4.5), (5.4)-(5.6), (5.19)-(5.21), (5.27)
motion: planar_point
gravity: [0, 0, -9.81]
plane_tilt_deg: 0
platform:
  mass: 0.5
home_mm_deg: [0, 0]
workspace:
  min_mm_deg: [-100, -120]
  max_mm_deg: [100, 150]
blocks:
  - name: lower
    guide: {type: line, origin_mm: [0, -287.63440860215053], direction: [1, 0], min_mm: -170, max_mm: 170}
    home_mm: 23
    max_speed: 0.75          # Sec. 4.4: the screw's expected operating speed, ~3550 rpm on its 12.7 mm lead
    max_acceleration: 7.5    # Sec. 4.4.2: the worst dynamic conditions the trolley was verified for
defaults:
  f_min: 5
  f_max: 94
  ea: 1960
# Motor limits (Table 4.4): APM SC05D on the upper pulleys, max torque 6.44 N m, max 3000 rpm; APM SA01A
# on the lower one, 0.955 N m, 5000 rpm (at the motor, before the 7:1 worm gear). Their spring brakes'
# holding torques are not given: no brake_torque (an ideal brake).
cables:
  - name: upper_right            # thesis pulley 1
    exit: {type: pulley, centre_mm: [450, 212.36559139784947], radius_mm: 23, axis: [0, 0, 1], reference_deg: 315}
    winch: {drum_radius_mm: 23, gear_ratio: 1, counts_per_turn: 10000, inertia: 1.092e-4,
            max_torque: 6.44, max_speed_rpm: 3000}   # SC05D, Table 4.4
  - name: upper_left             # thesis pulley 2
    exit: {type: pulley, centre_mm: [-450, 212.36559139784947], radius_mm: 23, axis: [0, 0, -1], reference_deg: 225}
    winch: {drum_radius_mm: 23, gear_ratio: 1, counts_per_turn: 10000, inertia: 1.092e-4,
            max_torque: 6.44, max_speed_rpm: 3000}   # SC05D, Table 4.4
  - name: lower                  # thesis pulley 3, on the moving block
    exit: {type: pulley, block: lower, centre_mm: [0, 0], radius_mm: 23, axis: [0, 0, -1], reference_deg: 0}
    spring: {stiffness: 26147, free_length_mm: 22.1}
    winch: {drum_radius_mm: 23, gear_ratio: 7, counts_per_turn: 8192, inertia: 2.205e-4,
            max_torque: 0.955, max_speed_rpm: 5000}  # SA01A, Table 4.4
# Device description (docs/robot-format.md "device"; thesis ch. 4-5).  Block coordinates are along the
# lower guide from its midpoint, travel [-170, 170] mm (Table 4.1).
device:
  control_rate: 500          # assumed: Sec. 5.2 caps the loop at 600 Hz (1.67 ms); 500 Hz is the nearest
                             # rate below it that is a whole number of the simulator's 0.1 ms steps
  brakes: all                # Sec. 4.3.1 (SC05D "equipped with ... a brake"), Table 4.4 (spring brakes on
                             # SC05D and SA01A), Table 4.7 (brake output on all three pulley-block drives)
  sensors:
    proximity:               # Sec. 4.11.3: inductive switches SI5-C0.8 "near the dead points of the travel";
                             # homing uses the left one (Sec. 5.4.2).  Positions and sensed widths are not
                             # given: assumed 10 mm inside each dead point, 5 mm of sensed travel.
      - {name: prox_left, block: lower, position_mm: -160, width_mm: 5}
      - {name: prox_right, block: lower, position_mm: 160, width_mm: 5}
    limits:                  # Sec. 4.11.3, 4.9.1: limit switches "at the actual dead points of the travel",
                             # in the safety circuit; assumed to trip 1 mm before the +-170 mm end stops
      - {name: limit_left, block: lower, position_mm: -169, side: lower}
      - {name: limit_right, block: lower, position_mm: 169, side: upper}
    potentiometer: true      # Sec. 4.11.4: VISHAY 157 on the right hinge of the table
    emergency_buttons: 2     # Sec. 4.9.1 "the emergency buttons" (plural, count not given): assumed 2
    pose_source: false       # none: the pose comes from the encoders' forward kinematics (Sec. 5.6.1)
  limits:
    # f_min, f_max: the cables' own (the default, so that a design that changes them keeps the
    # device consistent): f_min = 5 N (CoppiaMin, Sec. 5.4.1.1; Sec. 5.6.3), f_max = 94 N (Sec. 4.3.1)
    max_speed: 1.0           # Sec. 4.3.1: "a maximum linear speed v = 1 m/s at the end effector"
    max_interaction_force: 80  # none in the thesis: the SAFETY.md / issue 10 default
    max_motor_speed: 314.16  # Table 4.4: 3000 rpm, the lowest "Max RPM" of the cable motors (SC05D); the
                             # over-speed fault threshold, at the upper motors' physical limit (winch)
    # workspace: the robot's box (default)
  faults:
    encoder_window: 50       # Sec. 5.4.1.3 buffers "the last n encoder inputs", n not given: assumed 0.1 s
    following_error_mm: 5    # assumed: above the ~2 mm position accuracy of the device (Sec. 4.6.2, note 9)
    following_error_time: 0.02   # assumed (CiA 402 0x6066), 10 cycles at 500 Hz
    drive_lost_cycles: 3     # assumed, as SAFETY.md's heartbeat rule (Sec. 5.4.1.3 uses AM(axis))
    slack_time: 0.005        # issue 10 Sec. 4: tension below f_min / 2 for 5 ms
    tension_filter: 0.01     # assumed: the lower drive's 4e-3 N m ripple is 1.2 N of tension (G/r = 304 /m), 0.37 N filtered
    fk_residual_mm: 3        # assumed: above the ~2 mm accuracy (Sec. 4.6.2, note 9)
    free_run_speed: 87       # assumed: twice the 43.5 rad/s (415 rpm, Sec. 4.3.1) of the direct-drive
                             # torque-mode upper motors at the 1 m/s speed limit
    proximity_margin_mm: 2   # assumed: a silent prox_left is caught within 0.5 mm of its centre,
                             # -160 mm, well before limit_left
    watchdog_overrun: 0.5    # assumed: half a period late (the uRMC watchdog of Sec. 4.11.2.1 has no number)
    workspace_margin_mm: 25  # assumed: the force tunnel leaves the hand free within its radius r = 20 mm
                             # of the path (5.6.4), and polygon_sophia3's vertices lie 13.4 mm inside the
                             # box in x: the estimate may pass the box by the radius + 5 mm
  calibration:
    kind: table_point        # Sec. 5.4.2 (HOMING, ATTESAOKCALIBRAZIONE, ATTESARILASCIO), Sec. 5.6.3
    homing_block: lower      # Sec. 4.11.3: the screw axis has an incremental encoder and must be homed
    homing_switch: prox_left # Sec. 5.4.2: "until the trolley reaches the left proximity switch"
    homing_coarse_speed: 0.02   # Sec. 5.3.2 names coarse and fine speeds without values: assumed 20 mm/s
    homing_fine_speed: 0.002    # and 2 mm/s (screw lead 12.7 mm, Fig. 4.10: 94 and 9.4 rpm)
    home_offset_mm: -157.5   # Sec. 5.3.2 home offset: the coordinate of prox_left's edge facing the travel
                             # centre (-160 + 5/2 mm), so that s = 0 is the guide's midpoint
    hold_tension: 5          # Sec. 5.4.1.1 CoppiaMin: the torque for f_min = 5 N
    reference_point_mm_deg: [0, 0]   # Sec. 5.6.3 marks a point {x_cal, y_cal} without giving it: assumed
                             # the frame origin (centroid of the trapezium, Sec. 5.7), the robot's home
    calibration_block_mm: 23 # Sec. 5.4.1.1 PosInizVite: the trolley at the x of the reference point with
                             # the lower cable orthogonal to the guide (eq. 3.24): s = x_cal + r_p
    second_step_tension: 7   # Sec. 5.6.3 raises the upper tensions "up to a certain value": assumed 7 N.
                             # The lower motor keeps 5 N, so the new equilibrium (5.26) has
                             # 2 f sin(a) = 5 N with a the upper cables' angle below the pulleys:
                             # y ~ 40 mm at 7 N, inside the box (above 18 N it would leave it, y > 150)
    tension_ramp_time: 1.0   # assumed: "progressively incremented" (Sec. 5.6.3) over 1 s
