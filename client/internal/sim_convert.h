// Internal to the client library: the Simulator's connection, and the conversions between
// simulator.proto and the client's types.
#ifndef GLEAN_CLIENT_INTERNAL_SIM_CONVERT_H_
#define GLEAN_CLIENT_INTERNAL_SIM_CONVERT_H_

#include "client/internal/grpc_call_util.h"
#include "client/simulator_client.h"
#include "glean/v1/simulator.grpc.pb.h"
#include "glean/v1/simulator.pb.h"

namespace glean::client {

// Owned by its Simulator; thread-safe, as gRPC stubs are.
struct Simulator::Impl : internal::Connection<glean::v1::Simulator> {};

}  // namespace glean::client

namespace glean::client::internal {

void ToProto(const SimScene& scene, glean::v1::Scene* proto);
SimScene FromProto(const glean::v1::Scene& proto);
EpisodeReport FromProto(const glean::v1::EpisodeReport& proto);
void ToProto(const Perturbation& perturbation, glean::v1::Perturbation* proto);

}  // namespace glean::client::internal

#endif  // GLEAN_CLIENT_INTERNAL_SIM_CONVERT_H_
