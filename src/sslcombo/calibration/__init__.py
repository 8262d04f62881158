"""Calibration: measure a test bed's ball, kickers, redirects and robot response from vision alone.

The data type and its file (``Calibration``, ``load_calibration``, ``save_calibration``) import
nothing of the simulator or the routine, so the AI side may use them. The routine
(``calibration.routine.calibrate``), the test bed interface (``calibration.bed``) and the embedded
bed (``calibration.embedded``, which imports the simulator) are imported from their modules.
See docs/calibration.md.
"""

from .file import load_calibration, save_calibration
from .model import (BallFit, Calibration, KickerFit, Measured, ModelScore, RedirectFit, ResponseFit, VisionFit)

__all__ = ["BallFit", "Calibration", "KickerFit", "Measured", "ModelScore", "RedirectFit", "ResponseFit",
           "VisionFit", "load_calibration", "save_calibration"]
