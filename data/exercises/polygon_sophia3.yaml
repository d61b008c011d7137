# Point-to-point reaching on a regular hexagon for Sophia-3 (Zanotto thesis 5.6.4).
#
# Thesis 5.6.4 (line ~2510 of the seed): "point-to-point reaching tasks along straight line
# segments, wherein the start/end points are the vertexes of a regular polygon. Whenever a goal
# point is reached, the current goal point becomes the new starting point, and the new goal point
# is set to the farthest extreme of one of the adjacent sides of the polygon."  Read here as: from
# the vertex just reached, the next target is the far end of one of the two sides meeting there;
# this file keeps turning the same way (counter-clockwise), so every side is travelled once.
# The first task starts at the end-effector's current position (5.6.4: "Starting point ... coincides
# with the current position of the end-effector"), here home, the centre of the hexagon.
#
# Numbers (docs/exercises.md, "polygon_sophia3"):
#   * Hexagon of circumradius 100 mm about home (0, 0): a regular hexagon's side equals its radius, so
#     every movement, the first radial one included, is 100 mm long, the length of the reaching path
#     of the experiment of thesis 5.7 (x1 = (-15, 0), x2 = (85, 0) mm).
#   * Vertex 0 at 90 deg (toward the fixed pulleys): the vertices span x = +-86.6 mm, y = +-100 mm,
#     inside the robot's workspace box x in [-100, 100], y in [-120, 150] mm (data/robots/sophia3.yaml).
#   * 2.4 s per movement: 100 mm at 41.7 mm/s mean, the average speed measured in thesis 5.7
#     (41.3 mm/s); minimum-jerk (zero velocity and acceleration at every target).
#   * 1 s hold at each target (the "arrivato" state of 5.5 before the next task; the duration is
#     the therapist's choice and not given in the thesis).
# polygonReaching() with its default options builds the same trajectory (tests/test_trajectory.cpp).
name: polygon_sophia3
description: >-
  Reaching on a regular hexagon (circumradius 100 mm, vertex 0 at 90 deg) about home, counter-clockwise,
  from and back to the centre; 2.4 s minimum-jerk movements, 1 s holds
source: >-
  Zanotto thesis 5.6.4 (polygon task, next-target rule), 5.7 (100 mm path, 41.3 mm/s); docs/exercises.md
robot: sophia3
motion: planar_point
start_mm_deg: [0, 0]
defaults: {duration: 2.4, dwell: 1.0, time_law: minimum_jerk}
path:
  - to_mm_deg: [0, 100]                                  # vertex 0
  - to_mm_deg: [-86.60254037844386, 50]                  # vertex 1
  - to_mm_deg: [-86.60254037844386, -50]                 # vertex 2
  - to_mm_deg: [0, -100]                                 # vertex 3
  - to_mm_deg: [86.60254037844386, -50]                  # vertex 4
  - to_mm_deg: [86.60254037844386, 50]                   # vertex 5
  - to_mm_deg: [0, 100]                                  # vertex 0 again
  - {to_mm_deg: [0, 0], dwell: 0}                        # back to the centre
