"""Parameters of the simulated overhead camera and of what it looks at.

Defaults: the paper's AVT Stingray at SSL-Vision's default capture, 780 × 580
pixels at 60 fps (one frame every 14 ticks of the 840 Hz clock), about 4 m
above the middle of the 5 m × 3 m lab floor, with a wide lens of moderate
barrel distortion (k1 = −0.22) and a slightly decentred optical axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from vision.calibration import CameraCalibration


def _nonneg(name: str, value: float) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}: must be finite and >= 0, got {value!r}")


@dataclass(frozen=True)
class CameraImperfections:
    """What makes a real camera's frames imperfect (all seeded).

    Attributes:
        noise_std_dn: sensor noise, σ in digital numbers (0–255) per channel.
        noise_bank_frames: noise is drawn once for this many frames and a
            random one is added to each frame (fresh noise per frame would
            cost more than the rest of the rendering).
        blur_sigma_px: optical blur (Gaussian σ), px.
        vignetting: relative brightness loss at the image corner (cos⁴-like).
        light_spots: ceiling lights: number of bright spots on the floor.
        light_spot_gain: relative brightening at a spot's centre.
        color_gain_std: per-channel white-balance error, relative σ.
        shade_jitter_dn: per-video shift of each marker colour (paper and ink
            differ between fields), σ in digital numbers per channel.
    """

    noise_std_dn: float = 2.5
    noise_bank_frames: int = 8
    blur_sigma_px: float = 0.7
    vignetting: float = 0.25
    light_spots: int = 3
    light_spot_gain: float = 0.12
    color_gain_std: float = 0.04
    shade_jitter_dn: float = 8.0

    def __post_init__(self) -> None:
        for name in ("noise_std_dn", "blur_sigma_px", "vignetting", "light_spot_gain",
                     "color_gain_std", "shade_jitter_dn"):
            _nonneg(name, getattr(self, name))
        if self.noise_bank_frames < 1 or self.light_spots < 0:
            raise ValueError("noise_bank_frames: must be >= 1; light_spots: >= 0")
        if self.vignetting >= 1.0:
            raise ValueError("vignetting: must be < 1")

    @classmethod
    def none(cls) -> CameraImperfections:
        """An ideal camera: no noise, blur, uneven light or colour error."""
        return cls(0.0, 1, 0.0, 0.0, 0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class MarkerColors:
    """Colours (BGR, 0–255) of the scene under even white light.

    Printed marker colours as a camera sees them; the carpet green is darker
    and less saturated than the marker green, as on SSL fields.
    """

    carpet: tuple[int, int, int] = (45, 105, 40)
    line: tuple[int, int, int] = (225, 230, 230)
    outside: tuple[int, int, int] = (70, 95, 120)
    robot_top: tuple[int, int, int] = (28, 28, 30)
    robot_side: tuple[int, int, int] = (18, 18, 20)
    blue: tuple[int, int, int] = (205, 95, 25)
    yellow: tuple[int, int, int] = (30, 215, 235)
    pink: tuple[int, int, int] = (170, 70, 245)
    green: tuple[int, int, int] = (70, 235, 110)
    orange: tuple[int, int, int] = (25, 115, 250)


@dataclass(frozen=True)
class CameraParams:
    """Where the camera hangs and what lens it has.

    Attributes:
        width_px, height_px: image size.
        period_ticks: frame period in 840 Hz ticks (14 → 60 fps).
        focal_px: focal length.
        camera_xyz_m: optical centre in the world frame, m.
        yaw_rad: rotation about the vertical (0: image right = world +x).
        tilt_rad: lean of the optical axis towards world +x.
        dist_coeffs: k1 k2 p1 p2 k3.
        principal_offset_px: principal point offset from the image centre.
        imperfections: noise, blur, light, colour.
    """

    width_px: int = 780
    height_px: int = 580
    period_ticks: int = 14
    focal_px: float = 560.0
    camera_xyz_m: tuple[float, float, float] = (0.0, 0.0, 4.0)
    yaw_rad: float = 0.0
    tilt_rad: float = 0.0
    dist_coeffs: tuple[float, ...] = (-0.22, 0.06, 0.0005, -0.0003, 0.0)
    principal_offset_px: tuple[float, float] = (3.0, -2.0)
    imperfections: CameraImperfections = field(default_factory=CameraImperfections)

    def __post_init__(self) -> None:
        if self.width_px < 16 or self.height_px < 16:
            raise ValueError("width_px, height_px: must be >= 16")
        if self.period_ticks < 1:
            raise ValueError("period_ticks: must be >= 1")
        if not (self.focal_px > 0 and math.isfinite(self.focal_px)):
            raise ValueError("focal_px: must be finite and > 0")
        if not self.camera_xyz_m[2] > 0.5:
            raise ValueError("camera_xyz_m: the camera must hang above the field (z > 0.5 m)")

    @property
    def fps(self) -> float:
        """Frames per second (840 / period_ticks)."""
        return 840.0 / self.period_ticks

    def calibration(self) -> CameraCalibration:
        """The camera's exact calibration (what a perfect calibration would find)."""
        return CameraCalibration.looking_down(
            self.width_px, self.height_px, self.focal_px, self.camera_xyz_m, self.yaw_rad,
            self.tilt_rad, self.dist_coeffs, self.principal_offset_px)
