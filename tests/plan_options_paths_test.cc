// The two roads a plan's options take into the models, held to one result field by field: a
// served plan's (a glean.v1.PlanOptions message -> server::PlanOptionsFromProto) and a local
// plan's (cli::PlanOptionsToModels: the client library writes the message, the same function
// reads it). Every field of glean.v1.PlanOptions must be in the table below, so a field added to
// the wire fails here until the client library writes it.
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "cli/local_plan_backend.h"
#include "client/planner_client.h"
#include "glean/v1/planner.pb.h"
#include "gtest/gtest.h"
#include "server/planner_proto.h"

namespace glean {
namespace {

struct Field {
  std::string name;  // as glean.v1.PlanOptions spells it
  std::function<void(client::PlanOptions*)> set_client;
  std::function<void(glean::v1::PlanOptions*)> set_wire;
};

const std::vector<Field>& Fields() {
  static const std::vector<Field> fields = {
      {"iterations", [](client::PlanOptions* o) { o->iterations = 17; },
       [](glean::v1::PlanOptions* p) { p->set_iterations(17); }},
      {"rate", [](client::PlanOptions* o) { o->rate = 0.125; },
       [](glean::v1::PlanOptions* p) { p->set_rate(0.125); }},
      {"candidates", [](client::PlanOptions* o) { o->candidates = 9; },
       [](glean::v1::PlanOptions* p) { p->set_candidates(9); }},
      {"seed", [](client::PlanOptions* o) { o->seed = 1234567890123ull; },
       [](glean::v1::PlanOptions* p) { p->set_seed(1234567890123ull); }},
      {"progress_interval", [](client::PlanOptions* o) { o->progress_interval = 3; },
       [](glean::v1::PlanOptions* p) { p->set_progress_interval(3); }},
      {"include_best_plan", [](client::PlanOptions* o) { o->include_best_plan = true; },
       [](glean::v1::PlanOptions* p) { p->set_include_best_plan(true); }},
      {"return_all_candidates", [](client::PlanOptions* o) { o->return_all_candidates = true; },
       [](glean::v1::PlanOptions* p) { p->set_return_all_candidates(true); }},
      {"hold_frames", [](client::PlanOptions* o) { o->hold_frames = 4; },
       [](glean::v1::PlanOptions* p) { p->set_hold_frames(4); }},
      {"hold_dims",
       [](client::PlanOptions* o) {
         o->hold_dims = {1, 0};
       },
       [](glean::v1::PlanOptions* p) {
         p->add_hold_dims(1);
         p->add_hold_dims(0);
       }},
      {"warm_start", [](client::PlanOptions* o) { o->warm_start = true; },
       [](glean::v1::PlanOptions* p) { p->set_warm_start(true); }},
      {"stop_window", [](client::PlanOptions* o) { o->stop_window = 25; },
       [](glean::v1::PlanOptions* p) { p->set_stop_window(25); }},
      {"stop_tolerance", [](client::PlanOptions* o) { o->stop_tolerance = 0.02; },
       [](glean::v1::PlanOptions* p) { p->set_stop_tolerance(0.02); }},
  };
  return fields;
}

bool Same(const models::PlanOptionsRequest& a, const models::PlanOptionsRequest& b) {
  return a.iterations == b.iterations && a.rate == b.rate && a.candidates == b.candidates &&
         a.seed == b.seed && a.progress_interval == b.progress_interval &&
         a.include_best_plan == b.include_best_plan &&
         a.return_all_candidates == b.return_all_candidates && a.hold_frames == b.hold_frames &&
         a.hold_dims == b.hold_dims && a.warm_start == b.warm_start &&
         a.stop_window == b.stop_window && a.stop_tolerance == b.stop_tolerance;
}

TEST(PlanOptionsPathsTest, TheTableNamesEveryWireField) {
  std::set<std::string> wire, table;
  const google::protobuf::Descriptor* d = glean::v1::PlanOptions::descriptor();
  for (int i = 0; i < d->field_count(); ++i) wire.insert(d->field(i)->name());
  for (const Field& f : Fields()) table.insert(f.name);
  EXPECT_EQ(wire, table);
}

TEST(PlanOptionsPathsTest, ALocalAndAServedPlanReadEachFieldAlike) {
  for (const Field& f : Fields()) {
    SCOPED_TRACE(f.name);
    client::PlanOptions client_options;
    glean::v1::PlanOptions wire;
    f.set_client(&client_options);
    f.set_wire(&wire);
    const models::PlanOptionsRequest local = cli::PlanOptionsToModels(client_options);
    const models::PlanOptionsRequest served = server::PlanOptionsFromProto(wire);
    EXPECT_TRUE(Same(local, served));
    EXPECT_FALSE(Same(local, models::PlanOptionsRequest())) << "the field reached neither";
  }
}

}  // namespace
}  // namespace glean
