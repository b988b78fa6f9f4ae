#include "sim/servo.h"

#include <algorithm>
#include <cmath>

namespace glean::sim {

void StepJointServos(const ArmModel& arm, const JointVector& q_ref_rad,
                     const JointVector& qd_ref_rad_s, double dt_s, ServoState* state) {
  const double wn = arm.servo_natural_frequency_rad_s();
  const double zeta = arm.servo_damping_ratio();
  for (int i = 0; i < kJoints; ++i) {
    const JointSpec& j = arm.joint(i);
    double& q = state->q_rad[i];
    double& qd = state->qd_rad_s[i];
    const double torque_nm = std::clamp(
        j.inertia_kgm2 * (wn * wn * (q_ref_rad[i] - q) + 2 * zeta * wn * (qd_ref_rad_s[i] - qd)),
        -j.max_torque_nm, j.max_torque_nm);
    const double max_speed = j.max_speed_deg_s / kDegPerRad;
    qd = std::clamp(qd + torque_nm / j.inertia_kgm2 * dt_s, -max_speed, max_speed);
    q += qd * dt_s;
    const double lo = j.min_deg / kDegPerRad, hi = j.max_deg / kDegPerRad;
    if (q < lo || q > hi) {
      q = std::clamp(q, lo, hi);
      qd = 0;
    }
  }
}

double StepGripperWidth(const GripperSpec& gripper, double width_m, double target_width_m,
                        double dt_s) {
  const double target = std::clamp(target_width_m, 0.0, gripper.open_width_m);
  const double max_move = gripper.speed_m_s * dt_s;
  return width_m + std::clamp(target - width_m, -max_move, max_move);
}

}  // namespace glean::sim
