%YAML:1.0
---
# Parrot AR.Drone 2.0 bottom camera, 320x240 at 60 Hz. Not a calibration of a particular unit:
# a pinhole model from Parrot's published 64 degree diagonal field of view, which gives
# f = 200 / tan(32 deg) = 320 px, the principal point at the image centre and no distortion.
# Calibrate your own camera with `ground_station calibrate` for real flights.
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 320., 0., 159.5, 0., 320., 119.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
