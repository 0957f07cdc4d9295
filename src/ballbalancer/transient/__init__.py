"""Transients and run-ups of the full equations of motion."""

from ._batch import simulate_batch as simulate_batch
from ._profile import SpeedProfile as SpeedProfile
from ._simulate import default_ball_angles as default_ball_angles
from ._simulate import initial_state as initial_state
from ._simulate import simulate as simulate
from ._simulate import state_scales as state_scales
from ._trajectory import IntegratorOptions as IntegratorOptions
from ._trajectory import Trajectory as Trajectory
