%YAML:1.0
---
# Made by: drl-track --calibrate config/track-sim.yml --image empty.png --camera-height 2.0
# drl-track config: calibration and colour thresholds (config/README.md)
# Field frame of sim/field.h; metres. Corners: (-L/2,-W/2) (+L/2,-W/2) (+L/2,+W/2) (-L/2,+W/2) as u0 v0 u1 v1 ...
image_width: 640
image_height: 480
# Camera model (OpenCV): intrinsics, distortion k1 k2 p1 p2 k3, and pose: a field point X is at R(camera_rvec) X + camera_tvec
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 7.0160717811056486e+02, 0., 3.1950000000000000e+02, 0.,
       7.0160717811056486e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 2.5104163665630934e-03, -1.1762304171630799e-02, 0., 0., 0. ]
camera_rvec: [ 3.1237726317423817e+00, 2.7341642620030863e-02,
    4.7957326240460674e-02 ]
camera_tvec: [ -8.0734186700307492e-02, 1.8485178312587155e-02,
    2.0032801189065177e+00 ]
# Derived from the camera model (for reading; ignored on load):
field_corners_px: [ 2.1003151546822526e+01, 4.1919609423321685e+02,
    5.4911546676251760e+02, 4.2441391965869690e+02,
    5.5307618147359631e+02, 7.8117286994372265e+01,
    2.9708591848637287e+01, 6.5026633636045688e+01 ]
camera_position_m: [ 1.9172849102073970e-02, -1.5381575666559061e-02,
    2.0048408302189089e+00 ]
robot_top_height_m: 7.4999999999999997e-02
ball_height_m: 2.1350000000000001e-02
patch_distance_m: 3.7999999999999999e-02
patch_distance_tol: 4.0000000000000002e-01
robot_centre_offset_m: 0.
robot_size_m: 7.4999999999999997e-02
patch_size_m: [ 2.8000000000000001e-02, 5.9999999999999998e-02 ]
area_tol: [ 2.9999999999999999e-01, 3. ]
# OpenCV HSV: H 0..179, S, V 0..255; [h_lo, h_hi, s_lo, s_hi, v_lo, v_hi]
hsv_ball: [ 0, 22, 120, 255, 80, 255 ]
hsv_front: [ 138, 172, 100, 255, 80, 255 ]
hsv_back: [ 98, 124, 120, 255, 70, 255 ]
min_patch_area_px: 25
min_ball_area_px: 25
max_blob_area_px: 4000
morph_px: 3
coarse_step: 2
pose_fit: 1
ball_fit: 1
