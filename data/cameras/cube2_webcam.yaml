%YAML:1.0
---
# CUBE^2's autotuning webcam (Rodriguez-Leon et al. 2021, Sec. 5-6: a Logitech C920 PRO HD above
# the frame), in OpenCV's calibration format (FileStorage: camera_matrix, distortion_coefficients,
# image_width, image_height), plus camera_to_frame (4x4, m): p_frame = T p_camera.
#   - 640 x 480 frames; fx = fy = 655.56 px: the paper's home figures P = 42.49 px for L = 70 mm
#     at bZ_hp = 1080 mm give C_f = P bZ_hp / L = 655.56 px (eq. (9) in the form (10) inverts;
#     docs/vision.md: the paper prints 650.1, 0.8 % less).
#   - principal point 2.1 px right of and 1.7 px above the image centre, and the distortion
#     coefficients: ASSUMED, typical of a C920 calibrated at 640 x 480 (k1 = 0.085, k2 = -0.19,
#     k3 = 0.07, small tangential terms).
#   - camera_to_frame: the camera 1080 mm above the marker at home (the marker on the platform's
#     top face, z = d = 148 mm, so the camera at z = 1228 mm over the frame's centre), looking
#     straight down, its image x along -X and image rows along +Y of the robot's frame: the
#     orientation for which eqs (8) and (11) hold with their printed signs (docs/vision.md).
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 655.56, 0., 321.6, 0., 655.56, 237.8, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ 0.085, -0.19, 0.0009, -0.0006, 0.07 ]
camera_to_frame: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ -1., 0., 0., 0.,
           0., 1., 0., 0.,
           0., 0., -1., 1.228,
           0., 0., 0., 1. ]
