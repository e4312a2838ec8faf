%YAML:1.0
---
# For the synthetic camera's defaults (camera_default_config()). Made with:
#   drl-camera --script empty --frames 1 --png empty.png
#   drl-track --calibrate config/track-sim.yml --image empty.png --camera-height 2.0
# drl-track config: calibration and colour thresholds (config/README.md)
# Field frame of sim/field.h; metres. Corners: (-L/2,-W/2) (+L/2,-W/2) (+L/2,+W/2) (-L/2,+W/2) as u0 v0 u1 v1 ...
image_width: 640
image_height: 480
field_corners_px: [ 2.0966605631198512e+01, 4.1927497699114247e+02,
    5.4916125066311724e+02, 4.2437156669086346e+02,
    5.5305301704273040e+02, 7.8164447705022141e+01,
    2.9685036542829742e+01, 6.4972998414039168e+01 ]
camera_position_m: [ 1.7984005743974924e-02, -1.5697791130230697e-02,
    1.9999999999999996e+00 ]
robot_top_height_m: 7.4999999999999997e-02
ball_height_m: 2.1350000000000001e-02
patch_distance_m: 3.7999999999999999e-02
patch_distance_tol: 4.0000000000000002e-01
robot_centre_offset_m: 0.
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
