"""The robot: UR5 + gripper, kinematics, OMPL motion planning, skills, the pybullet world, URScript.

Imports nothing else of mimic; it takes poses and skill requests, never plans.
"""
