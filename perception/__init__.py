"""Perception: what a camera tells the robot.

Watching a person: the primitive recogniser (a CNN + LSTM over the frames of a video) and the
window filter that turns per-frame labels into key primitives. Seeing the workspace: detectors
(a learned instance segmenter, a colour baseline, the simulator's oracle), mask → pose by PCA,
and the camera calibration to the robot's base frame. Imports nothing else of mimic; torch and
OpenCV are imported inside the modules that need them.
"""
