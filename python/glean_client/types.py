"""Plain Python values for the planner's and simulator's messages, and their conversions.

Trajectories are row-major: values[t * len(names) + d] is frame t, dim d, in raw units.
"""

import dataclasses
from typing import List, Optional, Sequence, Tuple

from glean.v1 import planner_pb2

_KINDS = {planner_pb2.MODEL_KIND_GLEAN: 'glean', planner_pb2.MODEL_KIND_FM: 'fm',
          planner_pb2.MODEL_KIND_SI: 'si'}


@dataclasses.dataclass
class Trajectory:
    steps: int
    names: List[str]
    units: List[str]
    values: List[float]

    def rows(self):
        """The frames as a list of lists, one per step."""
        width = len(self.values) // self.steps if self.steps else 0
        return [self.values[t * width:(t + 1) * width] for t in range(self.steps)]

    @classmethod
    def from_proto(cls, message):
        return cls(steps=message.steps, names=list(message.names), units=list(message.units),
                   values=list(message.values))

    def to_proto(self):
        return planner_pb2.Trajectory(steps=self.steps, names=self.names, units=self.units,
                                      values=self.values)

    @classmethod
    def from_rows(cls, rows: Sequence[Sequence[float]], names=(), units=()):
        return cls(steps=len(rows), names=list(names), units=list(units),
                   values=[float(v) for row in rows for v in row])


@dataclasses.dataclass
class Dimension:
    name: str
    unit: str
    min: float
    max: float


@dataclasses.dataclass
class ModelInfo:
    name: str
    version: int
    versions: List[int]
    kind: str  # 'glean', 'fm' or 'si'
    timesteps: int
    dims: List[Dimension]
    goal_dims: List[int]
    default_iterations: int
    default_rate: float
    default_candidates: int
    default_step_iterations: int  # of a control session's steps after the first
    # A warm-started plan's (0: the cold ones); default_warm_iterations set, the model's control
    # sessions start warm unless they say otherwise.
    default_warm_candidates: int = 0
    default_warm_iterations: int = 0

    @classmethod
    def from_proto(cls, m):
        return cls(name=m.name, version=m.version, versions=list(m.versions),
                   kind=_KINDS.get(m.kind, 'unspecified'), timesteps=m.architecture.timesteps,
                   dims=[Dimension(d.name, d.unit, d.min, d.max) for d in m.architecture.dims],
                   goal_dims=list(m.goal_dims), default_iterations=m.plan_defaults.iterations,
                   default_rate=m.plan_defaults.rate,
                   default_candidates=m.plan_defaults.candidates,
                   default_step_iterations=m.plan_defaults.step_iterations,
                   default_warm_candidates=m.plan_defaults.warm_candidates,
                   default_warm_iterations=m.plan_defaults.warm_iterations)


@dataclasses.dataclass
class PlanAccepted:
    plan_id: str
    queue_position: int
    model: str
    version: int


@dataclasses.dataclass
class PlanProgress:
    iteration: int
    best_loss: float
    mean_loss: float
    goal_deviation: float
    kld: float
    best_plan: Optional[Trajectory]  # only with include_best_plan


@dataclasses.dataclass
class PlanResult:
    plan_id: str
    plan: Trajectory
    loss: float
    reconstruction: float
    complexity: List[float]
    kld_pq_sum: float
    kld_pq_mean: float
    goal_deviation: float
    iterations: int
    wall_time_s: float
    queue_time_s: float
    model: str
    version: int
    seed: int
    best_candidate: int
    candidate_losses: List[float]
    converged: bool = False  # the stop rule (stop_window) ended the iterations early


def plan_event_from_proto(event):
    """A PlanEvent as PlanAccepted, PlanProgress or PlanResult."""
    kind = event.WhichOneof('event')
    if kind == 'accepted':
        a = event.accepted
        return PlanAccepted(a.plan_id, a.queue_position, a.model, a.version)
    if kind == 'progress':
        p = event.progress
        return PlanProgress(p.iteration, p.best_loss, p.mean_loss, p.goal_deviation, p.kld,
                            Trajectory.from_proto(p.best_plan) if p.HasField('best_plan') else None)
    if kind == 'result':
        r = event.result
        return PlanResult(
            plan_id=r.plan_id, plan=Trajectory.from_proto(r.plan), loss=r.loss,
            reconstruction=r.reconstruction, complexity=list(r.complexity),
            kld_pq_sum=r.kld_pq_sum, kld_pq_mean=r.kld_pq_mean, goal_deviation=r.goal_deviation,
            iterations=r.iterations, wall_time_s=r.wall_time_s, queue_time_s=r.queue_time_s,
            model=r.model, version=r.version, seed=r.seed, best_candidate=r.best_candidate,
            candidate_losses=[c.loss for c in r.candidates],
            converged=r.stop_reason == planner_pb2.STOP_REASON_CONVERGED)
    raise ValueError('PlanEvent: no event set (%r)' % kind)


@dataclasses.dataclass
class Scene:
    """Two blocks and two discs as (x_cm, y_cm) on the table; task is (block, disc) or None."""
    blocks: List[Tuple[float, float]]
    discs: List[Tuple[float, float]]
    task: Optional[Tuple[int, int]] = None


@dataclasses.dataclass
class SimulatorDescription:
    frames: int
    frame_duration_s: float
    physics_dt_s: float
    dims: List[Dimension]  # min and max are 0: the simulator gives names and units only
    command_dims: List[int]
    goal_dims: List[int]
    home_frame: List[float]


@dataclasses.dataclass
class BlockOutcome:
    x_cm: float
    y_cm: float
    z_cm: float
    nearest_disc: int
    placement_error_cm: float
    on_disc: bool
    upright_on_table: bool


@dataclasses.dataclass
class Failure:
    kind: str
    frame: int
    block: int
    description: str


@dataclasses.dataclass
class EpisodeReport:
    success: bool
    placement_error_cm: float
    blocks: List[BlockOutcome]
    failures: List[Failure]
    simulated_time_s: float
    physics_steps: int
    wall_time_s: float
    frames: Optional[Trajectory]  # only with record_frames

    @classmethod
    def from_proto(cls, r):
        return cls(
            success=r.success, placement_error_cm=r.placement_error_cm,
            blocks=[BlockOutcome(b.x_cm, b.y_cm, b.z_cm, b.nearest_disc, b.placement_error_cm,
                                 b.on_disc, b.upright_on_table) for b in r.blocks],
            failures=[Failure(f.kind, f.frame, f.block, f.description) for f in r.failures],
            simulated_time_s=r.simulated_time_s, physics_steps=r.physics_steps,
            wall_time_s=r.wall_time_s,
            frames=Trajectory.from_proto(r.frames) if r.HasField('frames') else None)
