# CUBE^2 exercise 2: horizontal abduction and adduction of the shoulder (conventions in
# cube2_shoulder_flexion.yaml and docs/exercises.md).
#
# With the arm held forward, horizontal ab/adduction swings the hand on a horizontal circle about
# the shoulder.  The shoulder is taken 500 mm behind the wristband (shoulder-to-wrist length of an
# adult arm, about 0.3 + 0.25 m, Winter's segment lengths 0.186 H + 0.146 H for H = 1.65-1.75 m,
# shortened because the band sits on the forearm); turns of +-8 deg about the vertical axis through
# (-500, 0, 0) mm move the hand +-69.6 mm sideways (and 4.9 mm back), inside |y| <= 80 mm.
# Home -> left (2 s) -> right (3.5 s, 139 mm) -> home (2 s), 1 s holds at the sides, twice.
name: cube2_horizontal_abduction
description: >-
  Horizontal ab/adduction: the hand swings +-8 deg on a horizontal arc about a shoulder 500 mm behind
  home (+-69.6 mm sideways), 1 s holds at the sides, 2 repetitions, minimum-jerk
source: >-
  CUBE^2 paper Sec. 6 (four programmed exercises, start and end at home; shapes not given):
  defined in docs/exercises.md
robot: cube2
motion: spatial_rigid
start_mm_deg: [0, 0, 0, 0, 0, 0]
defaults: {time_law: minimum_jerk}
repeat: 2
path:
  - {arc: {centre_mm: [-500, 0, 0], axis: [0, 0, 1], angle_deg: 8}, duration: 2.0, dwell: 1.0}
  - {arc: {centre_mm: [-500, 0, 0], axis: [0, 0, 1], angle_deg: -16}, duration: 3.5, dwell: 1.0}
  - {arc: {centre_mm: [-500, 0, 0], axis: [0, 0, 1], angle_deg: 8}, duration: 2.0, dwell: 0.5}
