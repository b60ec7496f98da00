"""RMS and bias of pose errors, the shared check of the vision accuracy tests."""

import math

import numpy as np


class Accuracy:
    """Pose errors of many detections: RMS and mean (the bias) per coordinate.

    Also used by the other vision accuracy tests (detect, pipeline, tracker)."""

    def __init__(self, dx_m, dy_m, dh_rad):
        dx_m, dy_m, dh_rad = (np.asarray(a, dtype=np.float64) for a in (dx_m, dy_m, dh_rad))
        self.n = len(dx_m)
        self.rms_mm = 1000.0 * math.sqrt(float(np.mean(dx_m ** 2 + dy_m ** 2)))
        self.rms_deg = math.degrees(math.sqrt(float(np.mean(dh_rad ** 2))))
        self.mean_x_mm = 1000.0 * float(np.mean(dx_m))
        self.mean_y_mm = 1000.0 * float(np.mean(dy_m))
        self.mean_deg = math.degrees(float(np.mean(dh_rad)))

    def check(self, rms_mm: float, rms_deg: float, bias_mm: float | None = None,
              bias_deg: float | None = None) -> None:
        """RMS at most ``rms_mm`` and ``rms_deg``; with the bias bounds, |mean error| at most
        ``bias_mm`` in x and in y and ``bias_deg`` in heading, each separately."""
        assert self.rms_mm <= rms_mm, self
        assert self.rms_deg <= rms_deg, self
        if bias_mm is not None:
            assert abs(self.mean_x_mm) <= bias_mm, self
            assert abs(self.mean_y_mm) <= bias_mm, self
        if bias_deg is not None:
            assert abs(self.mean_deg) <= bias_deg, self

    def __repr__(self) -> str:
        return (f"Accuracy(n={self.n}: RMS {self.rms_mm:.3f} mm {self.rms_deg:.3f}°, mean x "
                f"{self.mean_x_mm:+.3f} mm y {self.mean_y_mm:+.3f} mm heading "
                f"{self.mean_deg:+.3f}°)")
