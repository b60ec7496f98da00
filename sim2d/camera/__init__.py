"""The simulated overhead camera: lens model, renderer, recorder (video, calibration, truth)."""

from sim2d.camera.model import CameraImperfections, CameraParams, MarkerColors
from sim2d.camera.recorder import CameraRecorder, TruthRow
from sim2d.camera.render import BallView, FrameRenderer, RobotView

__all__ = [
    "BallView",
    "CameraImperfections",
    "CameraParams",
    "CameraRecorder",
    "FrameRenderer",
    "MarkerColors",
    "RobotView",
    "TruthRow",
]
