"""The friction laws (3), (4): where the paper's fit of the drive's (4) stops dissipating."""

import numpy as np

from vts_control.core.friction import drive_friction, drive_friction_is_passive
from vts_control.core.parameters import ModelParameters

MODEL = ModelParameters()


def test_the_drive_friction_fit_is_passive_up_to_46_rad_s_and_not_beyond():
    # sigma < 0 in (4): the fit turns negative at speed (the docstring said about 10 rad/s)
    speeds = np.linspace(0.01, 46.4, 2000)
    assert np.all(drive_friction_is_passive(speeds, MODEL))
    assert np.all(drive_friction_is_passive(-speeds, MODEL))
    assert not drive_friction_is_passive(50.0, MODEL)
    assert drive_friction(50.0, MODEL) < 0.0 < drive_friction(2.0, MODEL)
