// RAII owners of ODE objects, and the per-thread set-up ODE needs. Only the simulator touches
// ODE, and only on threads where EnsureOdeThread() has run (every entry point of the simulator
// calls it first).
//
// ODE's default step threading is one process-wide object that is not thread-safe, so every
// world gets its own self-threaded implementation (MakeWorld), declared before the world.
//
// Destruction order matters: declare the threading and the world first, then the space and joint
// groups, then bodies, joints and geoms, so members are destroyed geoms first and the world last.
// Spaces are created with cleanup off, so a geom is destroyed only by its own handle.
#ifndef GLEAN_SIM_ODE_HANDLES_H_
#define GLEAN_SIM_ODE_HANDLES_H_

#include <ode/ode.h>

#include <cstdint>
#include <memory>

namespace glean::sim {

// Initialises ODE once per process and allocates its data for the calling thread once per
// thread (released when the thread exits). Thread-safe. It also routes ODE's informational
// messages (e.g. "LCP internal error" on a degenerate contact set, after which ODE carries on)
// away from stderr into a per-thread count.
void EnsureOdeThread();

// ODE messages seen on this thread so far.
int64_t OdeMessageCount();

struct OdeThreadingDeleter {
  void operator()(dxThreadingImplementation* t) const { dThreadingFreeImplementation(t); }
};
struct OdeWorldDeleter {
  void operator()(dxWorld* w) const { dWorldDestroy(w); }
};
struct OdeSpaceDeleter {
  void operator()(dxSpace* s) const { dSpaceDestroy(s); }
};
struct OdeJointGroupDeleter {
  void operator()(dxJointGroup* g) const { dJointGroupDestroy(g); }
};
struct OdeBodyDeleter {
  void operator()(dxBody* b) const { dBodyDestroy(b); }
};
struct OdeJointDeleter {
  void operator()(dxJoint* j) const { dJointDestroy(j); }
};
struct OdeGeomDeleter {
  void operator()(dxGeom* g) const { dGeomDestroy(g); }
};

using OdeThreading = std::unique_ptr<dxThreadingImplementation, OdeThreadingDeleter>;
using OdeWorld = std::unique_ptr<dxWorld, OdeWorldDeleter>;
using OdeSpace = std::unique_ptr<dxSpace, OdeSpaceDeleter>;
using OdeJointGroup = std::unique_ptr<dxJointGroup, OdeJointGroupDeleter>;
using OdeBody = std::unique_ptr<dxBody, OdeBodyDeleter>;
using OdeJoint = std::unique_ptr<dxJoint, OdeJointDeleter>;
using OdeGeom = std::unique_ptr<dxGeom, OdeGeomDeleter>;

// A world stepping on its own self-threaded implementation, which `threading` receives and must
// outlive the world.
inline OdeWorld MakeWorld(OdeThreading* threading) {
  threading->reset(dThreadingAllocateSelfThreadedImplementation());
  OdeWorld w(dWorldCreate());
  dWorldSetStepThreadingImplementation(
      w.get(), dThreadingImplementationGetFunctions(threading->get()), threading->get());
  return w;
}

// A simple space (deterministic pair order: the order geoms were added) with cleanup off.
inline OdeSpace MakeSimpleSpace() {
  OdeSpace s(dSimpleSpaceCreate(nullptr));
  dSpaceSetCleanup(s.get(), 0);
  return s;
}

}  // namespace glean::sim

#endif  // GLEAN_SIM_ODE_HANDLES_H_
