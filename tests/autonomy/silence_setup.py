"""The small three-goal scene and reactive silence model both silence test modules use."""

from __future__ import annotations

import numpy as np

from sapomdp.autonomy.geometry import directions
from sapomdp.autonomy.silence import ReactiveSilence
from sapomdp.config import Space

DIRS = directions(Space.THREE_D)
STEP = 0.01  #: m per action
GOALS = np.array([[0.6, 0.0, 0.9], [0.5, 0.3, 0.9], [0.4, -0.2, 0.85]])  #: m, workspace frame
SILENCE = ReactiveSilence(
    tolerance=0.5 * STEP,
    delay_steps=2,
    press_when_stalled=0.9,
    press_when_progressing=0.1,
    reach_radius=0.02,
)
CENTRE = np.array([0.5, 0.0, 0.9])  #: m, around the paper scene
