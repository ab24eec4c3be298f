"""A frame from a real camera: an Intel RealSense through pyrealsense2, where it is installed.

Only `mimic run --real` without `--image` comes here. The colour stream is asked for at the size
the calibration was made for; the frame is returned as RGB uint8.
"""

from __future__ import annotations

import numpy as np

from kb.errors import InputError


def capture_realsense(width: int, height: int, warmup: int = 15) -> np.ndarray:
    """One colour frame (after `warmup` frames for the exposure to settle)."""
    try:
        import pyrealsense2 as rs  # type: ignore[import-not-found]
    except ImportError:
        raise InputError(
            "no camera: pyrealsense2 is not installed",
            "give the workspace as --image FILE, or `pip install pyrealsense2` for a RealSense",
            "R120",
        ) from None
    pipeline = rs.pipeline()
    config = rs.config()
    config.enable_stream(rs.stream.color, width, height, rs.format.rgb8, 30)
    try:
        pipeline.start(config)
    except RuntimeError as exc:
        raise InputError(
            f"the RealSense did not start: {exc}", "is it plugged in, and free?", "R121"
        ) from None
    try:
        for _ in range(warmup):
            pipeline.wait_for_frames()
        frame = pipeline.wait_for_frames().get_color_frame()
        return np.asanyarray(frame.get_data()).copy()
    finally:
        pipeline.stop()
