# CUBE^2 exercise 1: forward-and-up reach (shoulder flexion with elbow extension).
#
# The CUBE^2 paper (seed 000, Sec. 6, line ~278) offers "four programmed exercise trajectories for
# upper arm rehabilitation" from the original CUBE paper [26] without giving their shapes; Sec. 6
# also requires every trajectory to start and end at the home position.  The four CUBE^2 exercises
# of data/exercises are defined in docs/exercises.md ("cube2_*"), with these conventions:
#   * frame of data/robots/cube2.yaml: z up along the prism axis; the patient is taken to face +x
#     (toward the eyelet column at azimuth 0), so +x is forward, y lateral, z up;
#   * the wristband stays at the home orientation (roll = pitch = yaw = 0);
#   * minimum-jerk movements at about 40 mm/s mean (the 41.3 mm/s of Zanotto thesis 5.7);
#   * every point inside the workspace box (|x|, |y|, |z| <= 80 mm) with inverse kinematics and
#     tensions in [0.5, 10.42] N balancing the platform's weight (tests/test_trajectory.cpp).
#
# This one: the wrist moves from home 70 mm forward and 40 mm up (80.6 mm, 2 s) and back, holding
# 1 s at the front and 0.5 s at home, three times (the anterior reach of shoulder-flexion training).
name: cube2_shoulder_flexion
description: >-
  Forward-and-up reach: home -> (70, 0, 40) mm -> home, 2 s each way, 1 s hold in front, 0.5 s at home,
  3 repetitions, minimum-jerk
source: >-
  CUBE^2 paper Sec. 6 (four programmed exercises, start and end at home; shapes not given):
  defined in docs/exercises.md
robot: cube2
motion: spatial_rigid
start_mm_deg: [0, 0, 0, 0, 0, 0]
defaults: {duration: 2.0, time_law: minimum_jerk}
repeat: 3
path:
  - {to_mm_deg: [70, 0, 40, 0, 0, 0], dwell: 1.0}
  - {to_mm_deg: [0, 0, 0, 0, 0, 0], dwell: 0.5}
