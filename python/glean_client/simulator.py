"""The client of glean-sim's glean.v1.Simulator service."""

from glean.v1 import simulator_pb2, simulator_pb2_grpc

from glean_client.connection import Connection
from glean_client.errors import translate_rpc_errors
from glean_client.types import Dimension, EpisodeReport, SimulatorDescription, Trajectory


def scene_to_proto(scene):
    message = simulator_pb2.Scene(
        blocks=[simulator_pb2.Point2(x_cm=x, y_cm=y) for x, y in scene.blocks],
        discs=[simulator_pb2.Point2(x_cm=x, y_cm=y) for x, y in scene.discs])
    if scene.task is not None:
        message.task.block, message.task.disc = scene.task
    return message


class Simulator(Connection):
    """A glean-sim serve at target. See Connection for the arguments, TLS, the token and
    threads; an episode may take longer than a plan, hence the longer default deadline."""

    STUB = simulator_pb2_grpc.SimulatorStub
    DEFAULT_TIMEOUT_S = 120.0

    @translate_rpc_errors
    def describe(self):
        """The arm: frames per plan, timing, the 17-dim layout and the home pose."""
        d = self._stub.Describe(simulator_pb2.DescribeRequest(), **self._call_options())
        return SimulatorDescription(
            frames=d.frames, frame_duration_s=d.frame_duration_s, physics_dt_s=d.physics_dt_s,
            dims=[Dimension(x.name, x.unit, 0.0, 0.0) for x in d.dims],
            command_dims=list(d.command_dims), goal_dims=list(d.goal_dims),
            home_frame=list(d.home_frame))

    @translate_rpc_errors
    def execute_plan(self, scene, plan, record_frames=False, frame_duration_s=0.0,
                     timeout_s=None):
        """Runs plan (a Trajectory, or rows of 17 raw values) in scene; returns EpisodeReport."""
        if not isinstance(plan, Trajectory):
            plan = Trajectory.from_rows(plan)
        request = simulator_pb2.ExecutePlanRequest(
            scene=scene_to_proto(scene), plan=plan.to_proto(), record_frames=record_frames,
            frame_duration_s=frame_duration_s)
        report = self._stub.ExecutePlan(request, **self._call_options(timeout_s))
        return EpisodeReport.from_proto(report)
