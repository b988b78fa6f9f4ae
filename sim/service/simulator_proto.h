// The one place on the simulator side that converts between simulator.proto messages and the
// simulator's types; it validates every field of a request once.
#ifndef GLEAN_SIM_SERVICE_SIMULATOR_PROTO_H_
#define GLEAN_SIM_SERVICE_SIMULATOR_PROTO_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "glean/v1/simulator.pb.h"
#include "sim/arm_model.h"
#include "sim/demonstrator.h"
#include "sim/episode.h"
#include "sim/report.h"
#include "sim/scene.h"

namespace glean::sim {

// INVALID_ARGUMENT naming the field: not exactly two blocks and two discs, a coordinate that is
// not finite, objects off the table or overlapping, a task naming no such block or disc.
absl::StatusOr<Scene> SceneFromProto(const glean::v1::Scene& proto);
void SceneToProto(const Scene& scene, glean::v1::Scene* proto);

// INVALID_ARGUMENT naming the field: a shape other than [options.frames, 17], values that are not
// finite, angles outside the joint limits, a gripper value outside [0, 100].
absl::StatusOr<FrameMatrix> PlanFromProto(const ArmModel& arm, const glean::v1::Trajectory& proto,
                                          const EpisodeOptions& options);

void FramesToProto(const FrameMatrix& frames, glean::v1::Trajectory* proto);
void ReportToProto(const EpisodeReport& report, glean::v1::EpisodeReport* proto);
void DescribeToProto(const ArmModel& arm, const EpisodeOptions& options,
                     glean::v1::SimulatorDescription* proto);
void DemonstrationToProto(int index, const Scene& scene, const Demonstration& demo,
                          glean::v1::Demonstration* proto);

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVICE_SIMULATOR_PROTO_H_
