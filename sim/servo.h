// The joint and gripper servos. Each joint is a PD position servo with velocity feed-forward on
// its own effective inertia: torque = I (wn^2 (q_ref - q) + 2 zeta wn (qd_ref - qd)), clamped to
// the joint's torque limit, the speed clamped to its speed limit, the angle to its range. The
// gripper opening moves toward its target at a fixed rate.
#ifndef GLEAN_SIM_SERVO_H_
#define GLEAN_SIM_SERVO_H_

#include "sim/arm_model.h"

namespace glean::sim {

struct ServoState {
  JointVector q_rad = JointVector::Zero();
  JointVector qd_rad_s = JointVector::Zero();
};

// One semi-implicit Euler step of dt_s. Pure; thread-safe.
void StepJointServos(const ArmModel& arm, const JointVector& q_ref_rad,
                     const JointVector& qd_ref_rad_s, double dt_s, ServoState* state);

// The gripper opening after dt_s, moving from `width_m` toward `target_width_m`.
double StepGripperWidth(const GripperSpec& gripper, double width_m, double target_width_m,
                        double dt_s);

}  // namespace glean::sim

#endif  // GLEAN_SIM_SERVO_H_
