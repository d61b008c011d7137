# The same samples as reach_2t.csv, written as YAML.
name: reach_2t_yaml
robot: sophia3
motion: planar_point
samples:
  columns: [t, x_mm, y_mm]
  rows:
    - [0, 0, 0]
    - [0.5, 5, 1]
    - [1.0, 20, 4]
    - [1.5, 40, 7]
    - [2.0, 55, 9]
    - [2.5, 60, 10]
