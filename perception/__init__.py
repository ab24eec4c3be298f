"""Perception: the primitive recogniser, the window filter, detectors and mask → pose.

Not built yet; see DESIGN.md. Imports nothing else of mimic.
"""
