"""A Python client of glean-server (Planner) and glean-sim (Simulator).

    from glean_client import Planner
    with Planner('127.0.0.1:50051') as planner:
        result = planner.plan('branching_strong', initial=[0.5, 0.05], goal=[0.2, 0.8])
"""

from glean_client.errors import GleanError
from glean_client.planner import Planner, PlanStream
from glean_client.simulator import Simulator
from glean_client.types import (BlockOutcome, Dimension, EpisodeReport, Failure, ModelInfo,
                                PlanAccepted, PlanProgress, PlanResult, Scene,
                                SimulatorDescription, Trajectory)

__all__ = ['BlockOutcome', 'Dimension', 'EpisodeReport', 'Failure', 'GleanError', 'ModelInfo',
           'PlanAccepted', 'PlanProgress', 'PlanResult', 'PlanStream', 'Planner', 'Scene',
           'Simulator', 'SimulatorDescription', 'Trajectory']
