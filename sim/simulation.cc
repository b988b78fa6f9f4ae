#include "sim/simulation.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/status_macros.h"
#include "sim/ik.h"

namespace glean::sim {
namespace {

// Geom ids, stored as the geoms' user data.
enum GeomId : int {
  kTableId = 0,
  kFloorId = 1,
  kBlock0Id = 2,   // kBlock0Id + b
  kFinger0Id = 4,  // kFinger0Id + f
  kPalmId = 6,
};

// ODE's user data is a void*; a geom's id rides in it as an integer and is never dereferenced.
int IdOf(dGeomID g) { return static_cast<int>(reinterpret_cast<intptr_t>(dGeomGetData(g))); }
void SetId(dGeomID g, int id) {
  dGeomSetData(g, reinterpret_cast<void*>(intptr_t{id}));  // NOLINT(performance-no-int-to-ptr)
}
bool IsBlock(int id) { return id == kBlock0Id || id == kBlock0Id + 1; }
bool IsGripper(int id) { return id >= kFinger0Id && id <= kPalmId; }

constexpr double kPalmThicknessM = 0.01;
constexpr double kPalmDepthM = 0.03;
constexpr int kMaxContactsPerPair = 4;

void ToOde(const Eigen::Matrix3d& r, dMatrix3 out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[4 * i + j] = r(i, j);
    out[4 * i + 3] = 0;
  }
}

Eigen::Matrix3d FromOde(const dReal* r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r[4 * i + j];
  }
  return m;
}

void SetBodyPose(dBodyID b, const Eigen::Vector3d& p, const Eigen::Matrix3d& r) {
  dMatrix3 m;
  ToOde(r, m);
  dBodySetPosition(b, p.x(), p.y(), p.z());
  dBodySetRotation(b, m);
}

// Friction by pair: finger pads grip, blocks slide on the table and on each other.
double FrictionOf(int a, int b) {
  if (a > b) std::swap(a, b);
  if (b >= kFinger0Id && b < kPalmId) return 1.0;
  if (b == kPalmId) return 0.5;
  if (a == kTableId || a == kFloorId) return 0.6;
  return 0.4;  // block on block
}

}  // namespace

absl::StatusOr<ContactRule> ParseContactRule(absl::string_view text, absl::string_view field) {
  if (text == "slide") return ContactRule::kSlide;
  if (text == "stall") return ContactRule::kStall;
  return absl::InvalidArgumentError(
      absl::StrCat(field, " = \"", absl::CEscape(text), "\"; need slide or stall"));
}

const char* ContactRuleName(ContactRule rule) {
  return rule == ContactRule::kSlide ? "slide" : "stall";
}

absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Create(const ArmModel& arm,
                                                               const Scene& scene, double dt_s,
                                                               ContactRule contact_rule) {
  GLEAN_RETURN_IF_ERROR(ValidateScene(scene));
  if (!(dt_s > 0 && dt_s <= 0.01)) {
    return absl::InvalidArgumentError("physics dt_s must be in (0, 0.01]");
  }
  EnsureOdeThread();
  return std::unique_ptr<Simulation>(new Simulation(arm, scene, dt_s, contact_rule));
}

Simulation::Simulation(const ArmModel& arm, const Scene& scene, double dt_s,
                       ContactRule contact_rule)
    : arm_(arm), dt_s_(dt_s), contact_rule_(contact_rule), width_m_(arm.gripper().open_width_m) {
  ode_messages_at_start_ = OdeMessageCount();
  servo_.q_rad = DegToRad(arm_.home_deg());
  frames_ = arm_.Frames(servo_.q_rad);
  const TableSpec& t = Table();
  const GripperSpec& g = arm_.gripper();

  world_ = MakeWorld(&threading_);
  dWorldSetGravity(world_.get(), 0, 0, -9.81);
  dWorldSetERP(world_.get(), 0.2);
  dWorldSetCFM(world_.get(), 1e-6);
  dWorldSetContactMaxCorrectingVel(world_.get(), 0.5);
  dWorldSetContactSurfaceLayer(world_.get(), 0.0005);
  dWorldSetAutoDisableFlag(world_.get(), 1);
  dWorldSetAutoDisableLinearThreshold(world_.get(), 0.005);
  dWorldSetAutoDisableAngularThreshold(world_.get(), 0.02);
  dWorldSetAutoDisableSteps(world_.get(), 20);
  dWorldSetAutoDisableTime(world_.get(), 0);
  space_ = MakeSimpleSpace();
  contact_group_.reset(dJointGroupCreate(0));

  // Table (a slab whose top is at top_z_cm) and the floor.
  const double tx = (t.x_max_cm - t.x_min_cm) / 100, ty = (t.y_max_cm - t.y_min_cm) / 100;
  table_geom_.reset(dCreateBox(space_.get(), tx, ty, 0.04));
  dGeomSetPosition(table_geom_.get(), (t.x_min_cm + t.x_max_cm) / 200,
                   (t.y_min_cm + t.y_max_cm) / 200, t.top_z_cm / 100 - 0.02);
  SetId(table_geom_.get(), kTableId);
  floor_geom_.reset(dCreatePlane(space_.get(), 0, 0, 1, 0));
  SetId(floor_geom_.get(), kFloorId);

  const double side_m = kBlockSizeCm / 100;
  for (int b = 0; b < kBlocks; ++b) {
    block_bodies_[b].reset(dBodyCreate(world_.get()));
    dMass m;
    dMassSetBoxTotal(&m, kBlockMassKg, side_m, side_m, side_m);
    dBodySetMass(block_bodies_[b].get(), &m);
    dBodySetPosition(block_bodies_[b].get(), scene.block_xy_cm[b].x() / 100,
                     scene.block_xy_cm[b].y() / 100, t.top_z_cm / 100 + side_m / 2);
    block_geoms_[b].reset(dCreateBox(space_.get(), side_m, side_m, side_m));
    dGeomSetBody(block_geoms_[b].get(), block_bodies_[b].get());
    SetId(block_geoms_[b].get(), kBlock0Id + b);
  }
  for (int f = 0; f < 2; ++f) {
    finger_bodies_[f].reset(dBodyCreate(world_.get()));
    dBodySetKinematic(finger_bodies_[f].get());
    dBodySetAutoDisableFlag(finger_bodies_[f].get(), 0);
    finger_geoms_[f].reset(
        dCreateBox(space_.get(), g.finger_width_m, g.finger_thickness_m, g.finger_length_m));
    dGeomSetBody(finger_geoms_[f].get(), finger_bodies_[f].get());
    SetId(finger_geoms_[f].get(), kFinger0Id + f);
  }
  palm_body_.reset(dBodyCreate(world_.get()));
  dBodySetKinematic(palm_body_.get());
  dBodySetAutoDisableFlag(palm_body_.get(), 0);
  palm_geom_.reset(dCreateBox(space_.get(), kPalmDepthM,
                              g.open_width_m + 2 * g.finger_thickness_m + 0.01, kPalmThicknessM));
  dGeomSetBody(palm_geom_.get(), palm_body_.get());
  SetId(palm_geom_.get(), kPalmId);
  PlaceGripperBodies(frames_.gripper, width_m_);
  for (int b = 0; b < kBlocks; ++b) last_sane_[b] = block(b);
  contacts_.reserve(64);
}

Simulation::~Simulation() = default;

BlockState Simulation::block(int b) const {
  dBodyID body = block_bodies_[b].get();
  BlockState s;
  const dReal* p = dBodyGetPosition(body);
  const dReal* v = dBodyGetLinearVel(body);
  s.position_m = Eigen::Vector3d(p[0], p[1], p[2]);
  s.rotation = FromOde(dBodyGetRotation(body));
  s.velocity_m_s = Eigen::Vector3d(v[0], v[1], v[2]);
  return s;
}

bool Simulation::BlocksAtRest() const {
  for (int b = 0; b < kBlocks; ++b) {
    dBodyID body = block_bodies_[b].get();
    if (!dBodyIsEnabled(body)) continue;
    const dReal* v = dBodyGetLinearVel(body);
    const dReal* w = dBodyGetAngularVel(body);
    if (std::hypot(v[0], v[1], v[2]) > 0.005 || std::hypot(w[0], w[1], w[2]) > 0.05) return false;
  }
  return true;
}

void Simulation::PlaceGripperBodies(const Pose& gripper, double width_m) {
  const GripperSpec& g = arm_.gripper();
  const double z = g.tip_below_centre_m - g.finger_length_m / 2;
  for (int f = 0; f < 2; ++f) {
    const double side = f == 0 ? 1 : -1;
    const Eigen::Vector3d local(0, side * (width_m / 2 + g.finger_thickness_m / 2), z);
    SetBodyPose(finger_bodies_[f].get(), gripper.position_m + gripper.rotation * local,
                gripper.rotation);
  }
  const Eigen::Vector3d palm(0, 0, -(g.palm_above_centre_m + kPalmThicknessM / 2));
  SetBodyPose(palm_body_.get(), gripper.position_m + gripper.rotation * palm, gripper.rotation);
}

void Simulation::SetGripperVelocities(const Pose& from, double from_width_m, const Pose& to,
                                      double to_width_m) {
  const Eigen::Vector3d w = RotationError(to.rotation, from.rotation) / dt_s_;
  const GripperSpec& g = arm_.gripper();
  const double z = g.tip_below_centre_m - g.finger_length_m / 2;
  auto set = [&](dBodyID body, const Eigen::Vector3d& local_from, const Eigen::Vector3d& local_to) {
    const Eigen::Vector3d p0 = from.position_m + from.rotation * local_from;
    const Eigen::Vector3d p1 = to.position_m + to.rotation * local_to;
    const Eigen::Vector3d v = (p1 - p0) / dt_s_;
    dBodySetLinearVel(body, v.x(), v.y(), v.z());
    dBodySetAngularVel(body, w.x(), w.y(), w.z());
  };
  for (int f = 0; f < 2; ++f) {
    const double side = f == 0 ? 1 : -1;
    set(finger_bodies_[f].get(),
        Eigen::Vector3d(0, side * (from_width_m / 2 + g.finger_thickness_m / 2), z),
        Eigen::Vector3d(0, side * (to_width_m / 2 + g.finger_thickness_m / 2), z));
  }
  const Eigen::Vector3d palm(0, 0, -(g.palm_above_centre_m + kPalmThicknessM / 2));
  set(palm_body_.get(), palm, palm);
}

bool Simulation::BelowTable(const ChainFrames& f, double width_m) const {
  const TableSpec& t = Table();
  const double top_m = t.top_z_cm / 100;
  auto over_table = [&](const Eigen::Vector3d& p) {
    return p.x() > t.x_min_cm / 100 && p.x() < t.x_max_cm / 100 && p.y() > t.y_min_cm / 100 &&
           p.y() < t.y_max_cm / 100;
  };
  auto low = [&](const Eigen::Vector3d& p, double clearance_m) {
    return p.z() < top_m + clearance_m && over_table(p);
  };
  if (low(f.wrist_m, 0.04) || low(f.elbow_m, 0.05)) return true;
  const GripperSpec& g = arm_.gripper();
  const Pose& gp = f.gripper;
  for (int s = -1; s <= 1; s += 2) {
    for (double y : {width_m / 2, width_m / 2 + g.finger_thickness_m}) {
      for (double x : {-g.finger_width_m / 2, g.finger_width_m / 2}) {
        if (low(gp.position_m + gp.rotation * Eigen::Vector3d(x, s * y, g.tip_below_centre_m), 0)) {
          return true;
        }
      }
    }
  }
  if (held_block_ >= 0) {
    const double h = kBlockSizeCm / 200;
    const Eigen::Vector3d centre = gp.position_m + gp.rotation * held_offset_m_;
    const Eigen::Matrix3d r = gp.rotation * held_rotation_;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner(c & 1 ? h : -h, c & 2 ? h : -h, c & 4 ? h : -h);
      if (low(centre + r * corner, -0.002)) return true;
    }
  }
  return false;
}

namespace {

// Points on the gripper's underside: the fingertips' corners, the palm's face (a grid, since the
// palm is wider than a block), and the corners of a held block.
constexpr int kMaxProbes = 8 + 2 * 13 + 8;
struct Probes {
  std::array<Eigen::Vector3d, kMaxProbes> p;
  int n = 0;
};

Probes GripperProbes(const GripperSpec& g, const Pose& gp, double width_m, bool holding,
                     const Eigen::Vector3d& held_offset_m, const Eigen::Matrix3d& held_rotation) {
  Probes out;
  for (int s = -1; s <= 1; s += 2) {
    for (double y : {width_m / 2, width_m / 2 + g.finger_thickness_m}) {
      for (double x : {-g.finger_width_m / 2, g.finger_width_m / 2}) {
        out.p[out.n++] =
            gp.position_m + gp.rotation * Eigen::Vector3d(x, s * y, g.tip_below_centre_m);
      }
    }
  }
  for (int i = 0; i < 13; ++i) {
    const double y = -0.06 + 0.01 * i;
    for (double x : {-kPalmDepthM / 2, kPalmDepthM / 2}) {
      out.p[out.n++] = gp.position_m + gp.rotation * Eigen::Vector3d(x, y, -g.palm_above_centre_m);
    }
  }
  if (holding) {
    const double h = kBlockSizeCm / 200;
    const Eigen::Vector3d centre = gp.position_m + gp.rotation * held_offset_m;
    const Eigen::Matrix3d r = gp.rotation * held_rotation;
    for (int c = 0; c < 8; ++c) {
      out.p[out.n++] = centre + r * Eigen::Vector3d(c & 1 ? h : -h, c & 2 ? h : -h, c & 4 ? h : -h);
    }
  }
  return out;
}

}  // namespace

Simulation::Press Simulation::PressedBlock(const ChainFrames& next, double next_width_m) const {
  // Every probe lies within 0.075 m of the gripper centre and a block within 0.045 m of its
  // centre: blocks farther than kNear from the gripper, now and next, cannot be pressed.
  constexpr double kNear = 0.16;
  std::array<bool, kBlocks> near{};
  bool any = false;
  for (int b = 0; b < kBlocks; ++b) {
    if (b == held_block_) continue;
    const dReal* p = dBodyGetPosition(block_bodies_[b].get());
    const Eigen::Vector3d c(p[0], p[1], p[2]);
    near[b] = (frames_.gripper.position_m - c).norm() < kNear ||
              (next.gripper.position_m - c).norm() < kNear;
    any = any || near[b];
  }
  Press press;
  if (!any) return press;
  const GripperSpec& g = arm_.gripper();
  const bool holding = held_block_ >= 0;
  const Probes now =
      GripperProbes(g, frames_.gripper, width_m_, holding, held_offset_m_, held_rotation_);
  const Probes then =
      GripperProbes(g, next.gripper, next_width_m, holding, held_offset_m_, held_rotation_);
  // A point over the top face may come down to clearance_m above it, and no nearer.
  const double h = kBlockSizeCm / 200, clearance_m = 0.0005;
  for (int b = 0; b < kBlocks; ++b) {
    if (!near[b]) continue;
    const BlockState s = block(b);
    // The block's face nearest to up, and the two axes across it.
    int up = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(s.rotation(2, k)) > std::abs(s.rotation(2, up))) up = k;
    }
    const double sign = s.rotation(2, up) > 0 ? 1 : -1;
    const int a1 = (up + 1) % 3, a2 = (up + 2) % 3;
    for (int i = 0; i < now.n; ++i) {
      const Eigen::Vector3d pn = s.rotation.transpose() * (now.p[i] - s.position_m);
      const Eigen::Vector3d pt = s.rotation.transpose() * (then.p[i] - s.position_m);
      const double z_now = sign * pn[up], z_then = sign * pt[up];
      const bool over_top = std::abs(pn[a1]) < h && std::abs(pn[a2]) < h && z_now >= h - 1e-4;
      const bool into_top = std::abs(pt[a1]) < h && std::abs(pt[a2]) < h &&
                            z_then < h + clearance_m && z_then < z_now;
      if (over_top && into_top) {
        // The first block pressed is the one reported; its deepest probe sets the lift.
        if (press.block < 0) press.block = b;
        if (press.block == b) press.depth_m = std::max(press.depth_m, h + clearance_m - z_then);
      }
    }
    if (press.block >= 0) return press;
  }
  return press;
}

bool Simulation::LiftOntoTop(Press press, double next_width_m, ServoState* next,
                             ChainFrames* next_frames) const {
  // Only a graze slides: a step that hardly moves sideways (under 1 cm/s: a descent onto the
  // top, the servo settling there) presses on the block, and the arm stalls on it as before.
  // How fast it goes down does not matter: the servo, lifted at every step, pulls down hard.
  const Eigen::Vector3d move = next_frames->gripper.position_m - frames_.gripper.position_m;
  if (move.head<2>().norm() < 0.01 * dt_s_) return false;
  // A few rounds: the lift also turns the gripper a little, which may bring another probe down.
  constexpr int kRounds = 4;
  constexpr double kMaxLiftM = 0.02;  // a graze, not a climb: deeper presses stall as before
  constexpr double kDamping = 1e-3;
  double lifted_m = 0;
  ServoState trial = *next;
  for (int round = 0; round < kRounds; ++round) {
    const double lift_m = press.depth_m + 1e-4;
    lifted_m += lift_m;
    if (lifted_m > kMaxLiftM) return false;
    // The least joint motion that raises the gripper centre by lift_m and keeps its
    // orientation and its sideways place (damped least squares on the geometric Jacobian).
    const Jacobian6 j = arm_.GeometricJacobian(trial.q_rad);
    Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();
    twist[2] = lift_m;
    const Eigen::Matrix<double, 6, 6> jjt =
        j * j.transpose() + kDamping * kDamping * Eigen::Matrix<double, 6, 6>::Identity();
    const JointVector dq = j.transpose() * jjt.ldlt().solve(twist);
    const JointVector q = arm_.ClampToLimits(trial.q_rad + dq);
    if (!(q - (trial.q_rad + dq)).isZero(1e-12)) return false;
    trial.q_rad = q;
    const ChainFrames f = arm_.Frames(q);
    if (BelowTable(f, next_width_m)) return false;
    press = PressedBlock(f, next_width_m);
    if (press.block < 0) {
      // The joints move as the lifted step moves them: the servo's velocity towards the block
      // goes, or it would build up step by step against the top face.
      trial.qd_rad_s = (trial.q_rad - servo_.q_rad) / dt_s_;
      *next = trial;
      *next_frames = f;
      return true;
    }
  }
  return false;
}

void Simulation::NearCallback(void* data, dGeomID a, dGeomID b) {
  Simulation* sim = static_cast<Simulation*>(data);
  const int ia = IdOf(a), ib = IdOf(b);
  if (!IsBlock(ia) && !IsBlock(ib)) return;  // only blocks collide with anything
  dContact c[kMaxContactsPerPair];
  const int n = dCollide(a, b, kMaxContactsPerPair, &c[0].geom, sizeof(dContact));
  if (n <= 0) return;
  const double mu = FrictionOf(ia, ib);
  for (int k = 0; k < n; ++k) {
    c[k].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c[k].surface.mu = mu;
    c[k].surface.soft_erp = 0.2;
    c[k].surface.soft_cfm = 1e-4;
    sim->contacts_.push_back(Contact{c[k], ia, ib});
  }
  for (int g : {ia, ib}) {
    const int other = g == ia ? ib : ia;
    if (!IsGripper(g) || !IsBlock(other)) continue;
    const int block = other - kBlock0Id;
    sim->touching_[g - kFinger0Id][block] = true;
  }
}

void Simulation::Collide() {
  contacts_.clear();
  for (auto& row : touching_) row.fill(false);
  dSpaceCollide(space_.get(), this, &Simulation::NearCallback);
}

bool Simulation::MoveBlock(int b, const Eigen::Vector2d& offset_m, std::string* why) {
  for (const GraspEvent& g : grasps_) {
    if (g.block == b) {
      *why = absl::StrFormat("block %d was grasped at %.3f s", b, g.time_s);
      return false;
    }
  }
  const BlockState s = block(b);
  const Eigen::Vector2d to_cm = 100 * (s.position_m.head<2>() + offset_m);
  const TableSpec& t = Table();
  const double half = kBlockSizeCm / 2;
  if (to_cm.x() - half < t.x_min_cm || to_cm.x() + half > t.x_max_cm ||
      to_cm.y() - half < t.y_min_cm || to_cm.y() + half > t.y_max_cm) {
    *why = absl::StrFormat("block %d would be off the table at (%.2f, %.2f) cm", b, to_cm.x(),
                           to_cm.y());
    return false;
  }
  const Eigen::Vector2d other_cm = 100 * block(1 - b).position_m.head<2>();
  if (BlockGapCm(to_cm, other_cm) < 0) {
    *why = absl::StrFormat("block %d would overlap block %d at (%.2f, %.2f) cm", b, 1 - b,
                           to_cm.x(), to_cm.y());
    return false;
  }
  dBodyID body = block_bodies_[b].get();
  dBodySetPosition(body, s.position_m.x() + offset_m.x(), s.position_m.y() + offset_m.y(),
                   s.position_m.z());
  dBodyEnable(body);
  last_sane_[b] = block(b);
  return true;
}

void Simulation::Grasp(int b) {
  held_block_ = b;
  const BlockState s = block(b);
  const Pose& gp = frames_.gripper;
  held_offset_m_ = gp.rotation.transpose() * (s.position_m - gp.position_m);
  held_rotation_ = gp.rotation.transpose() * s.rotation;
  dBodyID body = block_bodies_[b].get();
  dBodyEnable(body);
  dBodySetAutoDisableFlag(body, 0);
  hold_joint_.reset(dJointCreateFixed(world_.get(), nullptr));
  dJointAttach(hold_joint_.get(), palm_body_.get(), body);
  dJointSetFixed(hold_joint_.get());
  grasps_.push_back(GraspEvent{time_s_, b, 100 * held_offset_m_});
}

void Simulation::Release() {
  const int b = held_block_;
  hold_joint_.reset();
  held_block_ = -1;
  dBodySetAutoDisableFlag(block_bodies_[b].get(), 1);
  const BlockState s = block(b);
  double lowest = s.position_m.z();
  const double h = kBlockSizeCm / 200;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(c & 1 ? h : -h, c & 2 ? h : -h, c & 4 ? h : -h);
    lowest = std::min(lowest, (s.position_m + s.rotation * corner).z());
  }
  releases_.push_back(ReleaseEvent{time_s_, b, 100 * lowest - Table().top_z_cm});
}

void Simulation::GuardBlocks() {
  for (int b = 0; b < kBlocks; ++b) {
    dBodyID body = block_bodies_[b].get();
    const dReal* p = dBodyGetPosition(body);
    const dReal* v = dBodyGetLinearVel(body);
    const dReal* w = dBodyGetAngularVel(body);
    const dReal* q = dBodyGetQuaternion(body);
    bool sane = true;
    for (int k = 0; k < 3; ++k) {
      sane = sane && std::isfinite(p[k]) && std::isfinite(v[k]) && std::isfinite(w[k]);
    }
    for (int k = 0; k < 4; ++k) sane = sane && std::isfinite(q[k]);
    sane = sane && std::abs(p[0]) < 3 && std::abs(p[1]) < 3 && p[2] > -0.5 && p[2] < 3 &&
           std::hypot(v[0], v[1], v[2]) < 10 && std::hypot(w[0], w[1], w[2]) < 300;
    if (sane) {
      last_sane_[b].position_m = Eigen::Vector3d(p[0], p[1], p[2]);
      last_sane_[b].rotation = FromOde(dBodyGetRotation(body));
      continue;
    }
    unstable_.emplace_back(time_s_, b);
    if (held_block_ == b) Release();
    SetBodyPose(body, last_sane_[b].position_m, last_sane_[b].rotation);
    dBodySetLinearVel(body, 0, 0, 0);
    dBodySetAngularVel(body, 0, 0, 0);
  }
}

void Simulation::Step(const ArmCommand& command) {
  // The arm: servos, unless the step would take it into the table.
  ServoState next = servo_;
  StepJointServos(arm_, command.q_rad, command.qd_rad_s, dt_s_, &next);
  for (int i = 0; i < kJoints; ++i) {
    if (!std::isfinite(next.q_rad[i]) || !std::isfinite(next.qd_rad_s[i])) next = servo_;
  }
  gripper_command_ = std::clamp(command.gripper, 0.0, 100.0);
  const GripperSpec& g = arm_.gripper();
  const double target_width_m = gripper_command_ / 100 * g.open_width_m;
  if (held_block_ >= 0 && target_width_m > width_m_ + 0.002) Release();
  double next_width_m =
      held_block_ >= 0 ? width_m_ : StepGripperWidth(g, width_m_, target_width_m, dt_s_);
  ChainFrames next_frames = arm_.Frames(next.q_rad);
  bool stall = false;
  if (BelowTable(next_frames, next_width_m)) {
    if (first_table_stall_s_ < 0) first_table_stall_s_ = time_s_;
    ++table_stall_steps_;
    stall = true;
  } else if (const Press press = PressedBlock(next_frames, next_width_m); press.block >= 0) {
    const int b = press.block;
    if (contact_rule_ == ContactRule::kSlide &&
        LiftOntoTop(press, next_width_m, &next, &next_frames)) {
      if (first_block_slide_s_[b] < 0) first_block_slide_s_[b] = time_s_;
      ++block_slide_steps_[b];
    } else {
      if (first_block_stall_s_[b] < 0) first_block_stall_s_[b] = time_s_;
      ++block_stall_steps_[b];
      stall = true;
    }
  }
  if (stall) {
    next = servo_;
    next.qd_rad_s.setZero();
    next_frames = frames_;
  }

  // Contacts at the current pose; grasp when closing with both fingers on one block.
  PlaceGripperBodies(frames_.gripper, width_m_);
  Collide();
  if (held_block_ < 0 && next_width_m < width_m_) {
    for (int b = 0; b < kBlocks; ++b) {
      if (touching_[0][b] && touching_[1][b]) {
        Grasp(b);
        next_width_m = width_m_;
        break;
      }
    }
  }
  for (const Contact& c : contacts_) {
    const int held_id = kBlock0Id + held_block_;
    if (held_block_ >= 0 &&
        ((c.id_a == held_id && IsGripper(c.id_b)) || (c.id_b == held_id && IsGripper(c.id_a)))) {
      continue;
    }
    dJointID j = dJointCreateContact(world_.get(), contact_group_.get(), &c.contact);
    dJointAttach(j, dGeomGetBody(c.contact.geom.g1), dGeomGetBody(c.contact.geom.g2));
    // The gripper's bodies are kinematic: wake a resting block it touches.
    if (IsGripper(c.id_a) || IsGripper(c.id_b)) {
      dBodyEnable(block_bodies_[(IsBlock(c.id_a) ? c.id_a : c.id_b) - kBlock0Id].get());
    }
  }
  SetGripperVelocities(frames_.gripper, width_m_, next_frames.gripper, next_width_m);
  dWorldStep(world_.get(), dt_s_);
  dJointGroupEmpty(contact_group_.get());

  servo_ = next;
  frames_ = next_frames;
  width_m_ = next_width_m;
  time_s_ += dt_s_;
  ++steps_;
  GuardBlocks();
}

Frame Simulation::Observe() const {
  Frame f;
  f.head<kJoints>() = RadToDeg(servo_.q_rad);
  f[kGripperDim] = gripper_command_;
  f.segment<3>(kGripperXyzDim) = 100 * frames_.gripper.position_m;
  for (int b = 0; b < kBlocks; ++b) {
    const dReal* p = dBodyGetPosition(block_bodies_[b].get());
    f.segment<3>(BlockXyzDim(b)) = 100 * Eigen::Vector3d(p[0], p[1], p[2]);
  }
  return f;
}

}  // namespace glean::sim
