# mimic camera calibration (OpenCV camera frame: x right, y down, z forward; metres)
camera: top
width: 600
height: 600
intrinsics: {fx: 564.21794, fy: 564.21794, cx: 300.0, cy: 299.0}
pose:
  position: [0.5, 0.0, 1.0]
  rotation:
  - [0.0, -1.0, 0.0]
  - [-1.0, 0.0, 0.0]
  - [0.0, 0.0, -1.0]
table_z: 0.0
