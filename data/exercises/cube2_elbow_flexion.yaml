# CUBE^2 exercise 4: elbow flexion lift (conventions in cube2_shoulder_flexion.yaml and
# docs/exercises.md).
#
# With the upper arm still, elbow flexion raises the hand on a vertical circle about the elbow.
# The elbow is taken 250 mm behind the wristband (forearm length 0.146 H = 0.24-0.26 m for
# H = 1.65-1.75 m, Winter); a turn of 16 deg about the horizontal axis -y through (-250, 0, 0) mm
# lifts the hand 68.9 mm (and 9.7 mm back), inside z <= 80 mm.  Lift in 2 s, hold 1 s, lower in
# 2 s, rest 0.5 s, three times.  The wristband keeps its orientation (the box allows only +-10 deg).
name: cube2_elbow_flexion
description: >-
  Elbow flexion lift: the hand rises 16 deg on a vertical arc about an elbow 250 mm behind home
  (68.9 mm up), 1 s hold, back home, 3 repetitions, minimum-jerk
source: >-
  CUBE^2 paper Sec. 6 (four programmed exercises, start and end at home; shapes not given):
  defined in docs/exercises.md
robot: cube2
motion: spatial_rigid
start_mm_deg: [0, 0, 0, 0, 0, 0]
defaults: {duration: 2.0, time_law: minimum_jerk}
repeat: 3
path:
  - {arc: {centre_mm: [-250, 0, 0], axis: [0, -1, 0], angle_deg: 16}, dwell: 1.0}
  - {arc: {centre_mm: [-250, 0, 0], axis: [0, -1, 0], angle_deg: -16}, dwell: 0.5}
