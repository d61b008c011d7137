name: t
motion: planar_point
workspace: {min: [-0.1, -0.1], max: [0.1, 0.1]}
blocks:
  - {name: lower, guide: {type: line, origin: [0, -0.3], direction: [1, 0], min: -0.2, max: 0.2}, home: 0}
defaults: {f_min: 1, f_max: 100, winch: {drum_radius: 0.02, max_speed_rpm: 3000}}
cables:
  - {name: a, exit: {type: eyelet, point: [0.5, 0.3]}}
  - {name: b, exit: {type: eyelet, point: [-0.5, 0.3]}}
  - {name: c, exit: {type: eyelet, point: [0, 0], block: lower}}
device:
  limits:
    max_motor_speed: 400
