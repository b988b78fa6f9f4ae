// The arm simulator: one 80-frame episode (a demonstration executed as a plan, 0.1 s frames,
// 1 ms physics) on one core, episodes per second and the real-time factor; one scripted
// demonstration (IK and the simulation); and, for comparison, one physics step of the arm as a
// fully dynamic ODE chain (7 hinged links, a hand and two slider fingers, motors on every
// joint), the design the simulator does not use (sim/README.md).
#include <ode/ode.h>

#include <memory>
#include <vector>

#include "benchmark/benchmark.h"
#include "sim/demonstrator.h"
#include "sim/episode.h"
#include "sim/ode_handles.h"

namespace glean::sim {
namespace {

struct Fixture {
  ArmModel arm;
  Scene scene;
  FrameMatrix plan;
};

const Fixture& DemoFixture() {
  static const Fixture* f = [] {
    auto* f = new Fixture;
    f->scene = *SampleScene(f->arm, 42, TaskByIndex(0));
    f->plan = Demonstrate(f->arm, f->scene, DemoOptions())->frames;
    return f;
  }();
  return *f;
}

void BM_ArmEpisode(benchmark::State& st) {
  const Fixture& f = DemoFixture();
  double simulated_s = 0;
  for (auto _ : st) {
    absl::StatusOr<EpisodeReport> r = ExecutePlan(f.arm, f.scene, f.plan, EpisodeOptions());
    if (!r.ok() || !r->success) {
      st.SkipWithError("the episode failed");
      return;
    }
    simulated_s = r->simulated_time_s;
    benchmark::DoNotOptimize(r->placement_error_cm);
  }
  st.counters["episodes_per_s"] =
      benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["real_time_factor"] =
      benchmark::Counter(simulated_s, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["simulated_s"] = simulated_s;
}
BENCHMARK(BM_ArmEpisode)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ArmDemonstration(benchmark::State& st) {
  const Fixture& f = DemoFixture();
  for (auto _ : st) {
    absl::StatusOr<Demonstration> d = Demonstrate(f.arm, f.scene, DemoOptions());
    if (!d.ok()) {
      st.SkipWithError(std::string(d.status().message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(d->frames.data());
  }
  st.counters["demonstrations_per_s"] =
      benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ArmDemonstration)->Unit(benchmark::kMillisecond)->UseRealTime();

// The arm as dynamic ODE bodies at the home pose: links as capsules (masses of a 7-DOF arm of
// this class, ~20 kg in all), hinge joints with velocity motors servoing to the home angles,
// two slider fingers, and the two blocks resting on the table; dWorldStep at 1 ms.
// Kept in one piece (over 80 lines): it builds a throwaway ODE world that no product code has,
// body by body, only to time a step of it.
void BM_DynamicArmChainStep(benchmark::State& st) {
  EnsureOdeThread();
  const ArmModel arm;
  OdeThreading threading;
  OdeWorld world = MakeWorld(&threading);
  dWorldSetGravity(world.get(), 0, 0, -9.81);
  OdeSpace space = MakeSimpleSpace();
  OdeJointGroup contacts(dJointGroupCreate(0));
  std::vector<OdeBody> bodies;
  std::vector<OdeJoint> joints;
  std::vector<OdeGeom> geoms;
  const JointVector q = DegToRad(arm.home_deg());
  const ChainFrames f = arm.Frames(q);
  const double link_mass_kg[kJoints] = {4, 4, 3, 2.5, 1.5, 1, 0.8};
  // Body i spans from joint i's origin to the next one (the hand: from the wrist to the gripper).
  std::vector<Eigen::Vector3d> ends(f.origin_m.begin(), f.origin_m.end());
  ends.push_back(f.gripper.position_m);
  dBodyID parent = nullptr;
  for (int i = 0; i < kJoints; ++i) {
    Eigen::Vector3d a = ends[i], b = ends[i + 1];
    if ((b - a).norm() < 0.05) b = a + 0.05 * f.axis[i];  // co-located joints: a short stub
    bodies.emplace_back(dBodyCreate(world.get()));
    dBodyID body = bodies.back().get();
    dMass m;
    dMassSetCapsuleTotal(&m, link_mass_kg[i], 3, 0.04, (b - a).norm());
    dBodySetMass(body, &m);
    const Eigen::Vector3d c = (a + b) / 2;
    dBodySetPosition(body, c.x(), c.y(), c.z());
    joints.emplace_back(dJointCreateHinge(world.get(), nullptr));
    dJointID j = joints.back().get();
    dJointAttach(j, body, parent);
    dJointSetHingeAnchor(j, f.origin_m[i].x(), f.origin_m[i].y(), f.origin_m[i].z());
    dJointSetHingeAxis(j, f.axis[i].x(), f.axis[i].y(), f.axis[i].z());
    dJointSetHingeParam(j, dParamFMax, arm.joint(i).max_torque_nm);
    parent = body;
  }
  for (int k = 0; k < 2; ++k) {
    bodies.emplace_back(dBodyCreate(world.get()));
    dBodyID finger = bodies.back().get();
    dMass m;
    dMassSetBoxTotal(&m, 0.1, 0.02, 0.01, 0.05);
    dBodySetMass(finger, &m);
    const Eigen::Vector3d p =
        f.gripper.position_m + f.gripper.rotation * Eigen::Vector3d(0, k ? -0.05 : 0.05, 0);
    dBodySetPosition(finger, p.x(), p.y(), p.z());
    joints.emplace_back(dJointCreateSlider(world.get(), nullptr));
    dJointID j = joints.back().get();
    dJointAttach(j, finger, parent);
    const Eigen::Vector3d axis = f.gripper.rotation.col(1);
    dJointSetSliderAxis(j, axis.x(), axis.y(), axis.z());
    dJointSetSliderParam(j, dParamFMax, 20);
  }
  const Fixture& fx = DemoFixture();
  OdeGeom table(dCreateBox(space.get(), 0.55, 0.7, 0.04));
  dGeomSetPosition(table.get(), 0.475, 0.45, 0.58);
  for (int b = 0; b < kBlocks; ++b) {
    bodies.emplace_back(dBodyCreate(world.get()));
    dBodyID body = bodies.back().get();
    dMass m;
    dMassSetBoxTotal(&m, 0.1, 0.05, 0.05, 0.05);
    dBodySetMass(body, &m);
    dBodySetPosition(body, fx.scene.block_xy_cm[b].x() / 100, fx.scene.block_xy_cm[b].y() / 100,
                     0.625);
    geoms.emplace_back(dCreateBox(space.get(), 0.05, 0.05, 0.05));
    dGeomSetBody(geoms.back().get(), body);
  }
  struct Ctx {
    dWorldID world;
    dJointGroupID group;
  } ctx{world.get(), contacts.get()};
  auto near = [](void* data, dGeomID a, dGeomID b) {
    auto* c = static_cast<Ctx*>(data);
    dContact con[4];
    const int n = dCollide(a, b, 4, &con[0].geom, sizeof(dContact));
    for (int k = 0; k < n; ++k) {
      con[k].surface.mode = dContactApprox1;
      con[k].surface.mu = 0.6;
      dJointAttach(dJointCreateContact(c->world, c->group, &con[k]), dGeomGetBody(a),
                   dGeomGetBody(b));
    }
  };
  const double wn = 20;
  for (auto _ : st) {
    for (int i = 0; i < kJoints; ++i) {
      const double angle = dJointGetHingeAngle(joints[i].get());  // 0 at the home pose
      dJointSetHingeParam(joints[i].get(), dParamVel, -wn * angle);
    }
    dSpaceCollide(space.get(), &ctx, near);
    dWorldStep(world.get(), 0.001);
    dJointGroupEmpty(contacts.get());
  }
  st.counters["steps_per_s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  // An episode is ~8700 such steps (8 s of plan, the release and the settling).
  st.counters["projected_s_per_episode"] = benchmark::Counter(
      1.0 / 8700, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DynamicArmChainStep)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace glean::sim
