// The simulator side's conversion between simulator.proto messages and the simulator's types. It
// checks every field of a request with errors that name the wire field; sim/ checks the episode
// options and the plan again when it runs them.
#ifndef GLEAN_SIM_SERVICE_SIMULATOR_PROTO_H_
#define GLEAN_SIM_SERVICE_SIMULATOR_PROTO_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "glean/v1/simulator.pb.h"
#include "sim/arm_model.h"
#include "sim/demonstrator.h"
#include "sim/episode.h"
#include "sim/report.h"
#include "sim/scene.h"
#include "sim/stepped_episode.h"

namespace glean::sim {

// INVALID_ARGUMENT naming the field: not exactly two blocks and two discs, a coordinate that is
// not finite, objects off the table or overlapping, a task naming no such block or disc.
absl::StatusOr<Scene> SceneFromProto(const glean::v1::Scene& proto);

// A request's contact rule (UNSPECIFIED: `default_rule`); an unknown value is INVALID_ARGUMENT
// naming `field`.
absl::StatusOr<ContactRule> ContactRuleFromProto(int rule, ContactRule default_rule,
                                                 absl::string_view field);
void SceneToProto(const Scene& scene, glean::v1::Scene* proto);

// INVALID_ARGUMENT naming the field: a shape other than [options.frames, 17], values that are not
// finite, angles outside the joint limits, a gripper value outside [0, 100].
absl::StatusOr<FrameMatrix> PlanFromProto(const ArmModel& arm, const glean::v1::Trajectory& proto,
                                          const EpisodeOptions& options);

// The perturbations of a request; their values are checked by ValidateEpisodeOptions.
std::vector<Perturbation> PerturbationsFromProto(
    const google::protobuf::RepeatedPtrField<glean::v1::Perturbation>& proto);

// INVALID_ARGUMENT naming `field` ("step.command[3] (joint_3) = nan is not finite") unless there
// are 8 values (dims 0-7) within the joint limits and the gripper's range.
absl::StatusOr<Proprioception> CommandFromProto(
    const ArmModel& arm, const google::protobuf::RepeatedField<double>& proto,
    const std::string& field);

// The options and first command of a stepped episode from its start message over `defaults`;
// INVALID_ARGUMENT naming the field.
absl::StatusOr<EpisodeOptions> EpisodeStartFromProto(const ArmModel& arm,
                                                     const glean::v1::EpisodeStart& proto,
                                                     const EpisodeOptions& defaults,
                                                     Proprioception* first_command);

// A validated ExecutePlan request in the simulator's terms.
struct ExecuteInputs {
  Scene scene;
  FrameMatrix plan;
  EpisodeOptions options;
};

// Every field of an ExecutePlan request over `defaults` (the daemon's episode options):
// frame_duration_s, the perturbations, the scene and the plan; INVALID_ARGUMENT naming the field.
absl::StatusOr<ExecuteInputs> ValidateExecutePlanRequest(const ArmModel& arm,
                                                         const glean::v1::ExecutePlanRequest& p,
                                                         const EpisodeOptions& defaults);

void ObservedFrameToProto(int frame, const Frame& values, double simulated_time_s,
                          glean::v1::ObservedFrame* proto);
void FramesToProto(const FrameMatrix& frames, glean::v1::Trajectory* proto);
void ReportToProto(const EpisodeReport& report, glean::v1::EpisodeReport* proto);
void DescribeToProto(const ArmModel& arm, const EpisodeOptions& options,
                     glean::v1::SimulatorDescription* proto);
void DemonstrationToProto(int index, const Scene& scene, const Demonstration& demo,
                          glean::v1::Demonstration* proto);

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVICE_SIMULATOR_PROTO_H_
