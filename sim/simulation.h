// One episode's physical world: the ODE world with the table, the floor, two dynamic blocks and
// the gripper (two fingers and a palm) as kinematic bodies that follow the arm.
//
// The arm itself is kinematic with servo dynamics: its joints follow their commands through the
// joint servos (sim/servo.h), and forward kinematics places the gripper bodies every physics step.
// Only the gripper collides with the blocks; the arm cannot pass through the table (a step that
// would put a fingertip, the wrist, the elbow or a held block below the table top is not taken:
// the arm stalls against it, and the stall is recorded), nor press down through a block. A step
// that would take the underside of the gripper, or a held block, down into another block's top
// face is, by the default contact rule (kSlide) and when the step moves sideways at 1 cm/s or more
// (a graze), lifted by the least joint motion that keeps the underside on the top face, so the
// gripper slides over the block as a compliant arm would; a step slower sideways (a press), or
// one the lift cannot mend (more than 2 cm, into the table, past the joint limits), is not taken.
// The old rule (kStall) never takes such a step. Sideways, the gripper pushes blocks. Blocks are
// full rigid bodies: contacts with the table, each other, the fingers and the palm, friction,
// gravity.
//
// Grasping: while the gripper is closing, it grasps a block when both fingers touch it (ODE
// contacts); a fixed joint then holds the block to the palm with the offset it had, and the
// opening stays where it is. Opening the gripper releases it.
//
// Stepping is dWorldStep at a fixed dt, in a simple space, so the same scene and commands give
// bit-identical states. A block whose state turns non-finite or absurd is put back to its last
// sane state, at rest, and the event is recorded; a run never produces a NaN.
//
// Owned by one caller; not thread-safe. Create and use it on one thread.
#ifndef GLEAN_SIM_SIMULATION_H_
#define GLEAN_SIM_SIMULATION_H_

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/arm_frame.h"
#include "sim/arm_model.h"
#include "sim/ode_handles.h"
#include "sim/scene.h"
#include "sim/servo.h"

namespace glean::sim {

// What happens to a step that would press the gripper, or a held block, down into a block's top.
enum class ContactRule {
  kSlide,  // a graze is lifted onto the top face, sideways motion kept; a press stalls
  kStall,  // not taken: the arm stalls on the block (the rule of earlier results)
};

// "slide" or "stall", and back; INVALID_ARGUMENT naming `field` and the value.
absl::StatusOr<ContactRule> ParseContactRule(absl::string_view text, absl::string_view field);
const char* ContactRuleName(ContactRule rule);

// What the arm is told at one physics step.
struct ArmCommand {
  JointVector q_rad = JointVector::Zero();
  JointVector qd_rad_s = JointVector::Zero();  // feed-forward velocity
  double gripper = 100;                        // 0 closed .. 100 open
};

struct GraspEvent {
  double time_s = 0;
  int block = -1;
  Eigen::Vector3d offset_cm = Eigen::Vector3d::Zero();  // block centre in the gripper frame
};

struct ReleaseEvent {
  double time_s = 0;
  int block = -1;
  double height_above_table_cm = 0;  // of the block's lowest corner
};

struct BlockState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
};

class Simulation {
 public:
  // Validates the scene; starts at the arm's home pose, gripper open, blocks at rest.
  static absl::StatusOr<std::unique_ptr<Simulation>> Create(
      const ArmModel& arm, const Scene& scene, double dt_s,
      ContactRule contact_rule = ContactRule::kSlide);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Advances one physics step.
  void Step(const ArmCommand& command);

  // Moves block b by `offset_m` on the table (x, y; z ignored), keeping its velocity and waking
  // it. Refused (false, with the reason in *why) for a block that is held or was ever grasped,
  // or when the new place is off the table or overlaps the other block.
  bool MoveBlock(int b, const Eigen::Vector2d& offset_m, std::string* why);

  // The 17-dim frame now (dim 7 is the gripper command last given).
  Frame Observe() const;

  double time_s() const { return time_s_; }
  int64_t steps() const { return steps_; }
  double dt_s() const { return dt_s_; }
  const ServoState& servo() const { return servo_; }
  const ChainFrames& arm_frames() const { return frames_; }
  double gripper_width_m() const { return width_m_; }
  int held_block() const { return held_block_; }
  BlockState block(int b) const;
  // True when both blocks are at rest (asleep, or slower than 5 mm/s and 0.05 rad/s).
  bool BlocksAtRest() const;

  const std::vector<GraspEvent>& grasps() const { return grasps_; }
  const std::vector<ReleaseEvent>& releases() const { return releases_; }
  // The first time the arm stalled against the table (-1: never) and the number of such steps.
  double first_table_stall_s() const { return first_table_stall_s_; }
  int64_t table_stall_steps() const { return table_stall_steps_; }
  // The first time the arm was stopped pressing down on block b (-1: never) and the number of
  // such steps.
  double first_block_stall_s(int b) const { return first_block_stall_s_[b]; }
  int64_t block_stall_steps(int b) const { return block_stall_steps_[b]; }
  // The first time a step was lifted onto block b's top to slide over it (kSlide; -1: never)
  // and the number of such steps.
  double first_block_slide_s(int b) const { return first_block_slide_s_[b]; }
  int64_t block_slide_steps(int b) const { return block_slide_steps_[b]; }
  // ODE solver messages during this simulation (a degenerate contact set; ODE carries on).
  int64_t solver_messages() const { return OdeMessageCount() - ode_messages_at_start_; }
  // (time, block) of every step where a block's state was insane and was restored.
  const std::vector<std::pair<double, int>>& unstable_events() const { return unstable_; }

 private:
  struct Contact {
    dContact contact;
    int id_a, id_b;  // geom ids (GeomId in simulation.cc)
  };
  // A step that would press down on a block: the block and how far below its top face (plus
  // the clearance) the deepest probe would go.
  struct Press {
    int block = -1;
    double depth_m = 0;
  };
  Simulation(const ArmModel& arm, const Scene& scene, double dt_s, ContactRule contact_rule);
  static void NearCallback(void* data, dGeomID a, dGeomID b);
  void Collide();
  bool BelowTable(const ChainFrames& f, double width_m) const;
  Press PressedBlock(const ChainFrames& next, double next_width_m) const;
  // kSlide: lifts `next` (joints and frames) until it no longer presses; false if it cannot.
  bool LiftOntoTop(Press press, double next_width_m, ServoState* next,
                   ChainFrames* next_frames) const;
  void PlaceGripperBodies(const Pose& gripper, double width_m);
  void SetGripperVelocities(const Pose& from, double from_width_m, const Pose& to,
                            double to_width_m);
  void Grasp(int b);
  void Release();
  void GuardBlocks();

  const ArmModel arm_;
  const double dt_s_;
  const ContactRule contact_rule_;
  double time_s_ = 0;
  int64_t steps_ = 0;
  ServoState servo_;
  ChainFrames frames_;
  double width_m_;
  double gripper_command_ = 100;
  int held_block_ = -1;
  Eigen::Vector3d held_offset_m_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d held_rotation_ = Eigen::Matrix3d::Identity();  // block in the gripper frame

  // ODE objects; declaration order is destruction order reversed (ode_handles.h).
  OdeThreading threading_;
  OdeWorld world_;
  OdeSpace space_;
  OdeJointGroup contact_group_;
  std::array<OdeBody, kBlocks> block_bodies_;
  std::array<OdeBody, 2> finger_bodies_;
  OdeBody palm_body_;
  OdeJoint hold_joint_;
  OdeGeom table_geom_, floor_geom_;
  std::array<OdeGeom, kBlocks> block_geoms_;
  std::array<OdeGeom, 2> finger_geoms_;
  OdeGeom palm_geom_;

  std::vector<Contact> contacts_;                        // scratch of the current step
  std::array<std::array<bool, kBlocks>, 3> touching_{};  // [finger 0, finger 1, palm][block]
  std::array<BlockState, kBlocks> last_sane_;

  std::vector<GraspEvent> grasps_;
  std::vector<ReleaseEvent> releases_;
  double first_table_stall_s_ = -1;
  int64_t table_stall_steps_ = 0;
  std::vector<std::pair<double, int>> unstable_;
  int64_t ode_messages_at_start_ = 0;
  std::array<double, kBlocks> first_block_stall_s_ = {-1, -1};
  std::array<int64_t, kBlocks> block_stall_steps_ = {0, 0};
  std::array<double, kBlocks> first_block_slide_s_ = {-1, -1};
  std::array<int64_t, kBlocks> block_slide_steps_ = {0, 0};
};

}  // namespace glean::sim

#endif  // GLEAN_SIM_SIMULATION_H_
