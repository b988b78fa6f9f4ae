// Internal to the client library: the Planner's connection, and the conversions between
// planner.proto's options and Control messages and the client's types.
#ifndef GLEAN_CLIENT_INTERNAL_PLANNER_CONVERT_H_
#define GLEAN_CLIENT_INTERNAL_PLANNER_CONVERT_H_

#include "client/control_session.h"
#include "client/internal/grpc_call_util.h"
#include "client/planner_client.h"
#include "glean/v1/planner.grpc.pb.h"
#include "glean/v1/planner.pb.h"

namespace glean::client {

// Owned by its Planner; thread-safe, as gRPC stubs are.
struct Planner::Impl : internal::Connection<glean::v1::Planner> {};

}  // namespace glean::client

namespace glean::client::internal {

// The one conversion of a plan's options to the wire, for a PlanRequest's and a ControlStart's.
void ToProto(const PlanOptions& options, glean::v1::PlanOptions* proto);
void ToProto(const ControlSettings& settings, glean::v1::ControlStart* proto);
ControlStep FromProto(const glean::v1::ControlStep& proto);

}  // namespace glean::client::internal

#endif  // GLEAN_CLIENT_INTERNAL_PLANNER_CONVERT_H_
