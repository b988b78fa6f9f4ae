"""The client of glean-server's glean.v1.Planner service."""

from glean.v1 import planner_pb2, planner_pb2_grpc
import grpc

from glean_client.connection import Connection
from glean_client.errors import GleanError, translate_rpc_errors
from glean_client.types import ModelInfo, PlanResult, plan_event_from_proto


class PlanStream:
    """The events of one Plan call: iterate for PlanAccepted, PlanProgress... and PlanResult.

    Owned by the caller; one thread iterates. cancel() (from any thread) ends the call from this
    side; iterating then raises GleanError('CANCELLED').
    """

    def __init__(self, call):
        self._call = call

    def __iter__(self):
        try:
            for event in self._call:
                yield plan_event_from_proto(event)
        except grpc.RpcError as error:
            raise GleanError.from_rpc_error(error) from None

    def cancel(self):
        self._call.cancel()


class Planner(Connection):
    """A glean-server at target. See Connection for the arguments, TLS, the token and threads."""

    STUB = planner_pb2_grpc.PlannerStub

    @translate_rpc_errors
    def list_models(self):
        """Every served model at its highest version, as ModelInfo."""
        response = self._stub.ListModels(planner_pb2.ListModelsRequest(), **self._call_options())
        return [ModelInfo.from_proto(m) for m in response.models]

    @translate_rpc_errors
    def get_model(self, name, version=0):
        """One model (version 0: the highest loaded); GleanError('NOT_FOUND') if unknown."""
        request = planner_pb2.GetModelRequest(name=name, version=version)
        return ModelInfo.from_proto(self._stub.GetModel(request, **self._call_options()))

    def plan_events(self, model, initial, goal, version=0, iterations=0, rate=0.0, candidates=0,
                    seed=0, progress_interval=0, include_best_plan=False,
                    return_all_candidates=False, hold_frames=0, hold_dims=(), warm_start=None,
                    stop_window=0, stop_tolerance=0.0, timeout_s=None):
        """Starts a plan; returns its PlanStream. Options left at 0 take the model's defaults.

        initial is the first frame (every dim, raw units); goal the values of the model's
        goal_dims in that order. warm_start None plans cold, as False does.
        """
        options = planner_pb2.PlanOptions(
            iterations=iterations, rate=rate, candidates=candidates, seed=seed,
            progress_interval=progress_interval, include_best_plan=include_best_plan,
            return_all_candidates=return_all_candidates, hold_frames=hold_frames,
            hold_dims=list(hold_dims), stop_window=stop_window, stop_tolerance=stop_tolerance)
        if warm_start is not None:
            options.warm_start = warm_start
        request = planner_pb2.PlanRequest(model=model, version=version, initial=list(initial),
                                          goal=list(goal), options=options)
        return PlanStream(self._stub.Plan(request, **self._call_options(timeout_s)))

    def plan(self, model, initial, goal, on_event=None, **options):
        """Plans and returns the PlanResult; on_event(event) sees every event before it.

        options are plan_events' keyword arguments.
        """
        for event in self.plan_events(model, initial, goal, **options):
            if on_event is not None:
                on_event(event)
            if isinstance(event, PlanResult):
                return event
        raise GleanError('INTERNAL', 'the plan stream of model %r ended without a result' % model)

    @translate_rpc_errors
    def cancel_plan(self, plan_id):
        """Stops a queued or running plan by id; its stream ends CANCELLED."""
        self._stub.CancelPlan(planner_pb2.CancelPlanRequest(plan_id=plan_id),
                              **self._call_options())
