# CUBE^2 exercise 3: a circle in the frontal plane (shoulder circumduction: abduction, flexion,
# adduction and extension in turn; conventions in cube2_shoulder_flexion.yaml and
# docs/exercises.md).
#
# The frontal (coronal) plane of a patient facing +x is the y-z plane.  The hand moves 50 mm to the
# side (1.5 s), draws two circles of radius 50 mm about home in that plane (628 mm in 16 s,
# 39 mm/s mean; counter-clockwise about +x seen from the front), and returns home (1.5 s).
name: cube2_frontal_circle
description: >-
  Frontal-plane circle: home -> (0, 50, 0) mm, two turns of radius 50 mm about home in the y-z plane
  (16 s), back home; minimum-jerk
source: >-
  CUBE^2 paper Sec. 6 (four programmed exercises, start and end at home; shapes not given):
  defined in docs/exercises.md
robot: cube2
motion: spatial_rigid
start_mm_deg: [0, 0, 0, 0, 0, 0]
defaults: {time_law: minimum_jerk}
path:
  - {to_mm_deg: [0, 50, 0, 0, 0, 0], duration: 1.5, dwell: 0.5}
  - {arc: {centre_mm: [0, 0, 0], axis: [1, 0, 0], angle_deg: 720}, duration: 16.0, dwell: 0.5}
  - {to_mm_deg: [0, 0, 0, 0, 0, 0], duration: 1.5}
