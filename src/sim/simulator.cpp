#include "sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "model/robot_build.hpp"
#include "sim/sim_impl.hpp"

namespace frugal::sim {
namespace {

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument("frugal::sim::Simulator: " + what); }

void check_vector(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Index n, const char* name) {
  if (x.size() != n) invalid(std::string(name) + " has size " + std::to_string(x.size()) + ", expected " + std::to_string(n));
  if (!x.allFinite()) invalid(std::string(name) + " has a NaN or infinite entry");
}

}  // namespace

Simulator::Simulator(const model::RobotDescription& robot, const Settings& settings) : impl_(std::make_unique<SimImpl>()) {
  if (!(settings.timestep_s > 0) || !std::isfinite(settings.timestep_s)) invalid("timestep_s must be positive");
  if (!(settings.friction > 0) || !std::isfinite(settings.friction)) invalid("friction must be positive");
  SimImpl& s = *impl_;
  s.robot = robot;
  // The same model the controller's Model compiles (model/robot_build.hpp), a copy of our own.
  model::ProblemList problems(robot.path);
  model::BuiltRobot built = model::build_robot(robot, problems);
  // The servo is explicit: refuse gains that this step cannot integrate (the message names the file,
  // the joint, the gain and the ways out).
  if (problems.empty()) model::check_servo_stiffness(robot, built, settings.timestep_s, problems);
  problems.throw_if_any();
  s.owned = std::move(built.m);
  s.m = s.owned.get();
  mjModel* m = s.m;
  m->opt.timestep = settings.timestep_s;
  // frugal computes every servo torque itself (its clamp is on the sum kp e + kv ė + τ_ff, which an
  // actuator pair cannot do) and applies it as a generalized force, qfrc_applied: the robot's file
  // needs no actuators, and those it has stay idle.
  m->opt.disableflags |= mjDSBL_ACTUATION;

  s.base_body = built.base_body;
  s.torso_body = built.torso_body;
  s.layout.base_qpos = m->jnt_qposadr[0];
  s.layout.base_qvel = m->jnt_dofadr[0];
  const int nj = static_cast<int>(built.joints.size());
  s.kp.resize(nj);
  s.kv.resize(nj);
  s.torque_limit.resize(nj);
  for (int j = 0; j < nj; ++j) {
    const model::Joint& joint = built.joints[j];
    s.layout.joint_qpos.push_back(joint.q_index);
    s.layout.joint_qvel.push_back(joint.v_index);
    // Passive joints and mimic followers have gains and limit 0, so the servo law gives them τ = 0;
    // the followers move with their drivers through the model's joint equalities.
    s.kp[j] = joint.kp;
    s.kv[j] = joint.kv;
    s.torque_limit[j] = joint.torque_limit;
  }

  // Contacts: the floor-contact bodies (the feet) may touch the floor; anything else touching it is a fall.
  s.is_foot_body.assign(m->nbody, 0);
  for (int b : built.floor_contact_bodies) s.is_foot_body[b] = 1;
  s.contact_sites = built.left_contacts;
  s.contact_sites.insert(s.contact_sites.end(), built.right_contacts.begin(), built.right_contacts.end());
  for (int g = 0; g < m->ngeom; ++g)  // the simulated friction: floor (world geoms) and soles
    if (m->geom_bodyid[g] == 0 || (s.is_foot_body[m->geom_bodyid[g]] && m->geom_contype[g] != 0))
      m->geom_friction[3 * g] = settings.friction;
  s.fall_height = robot.fall_height_m;

  s.d = mj_makeData(m);
  if (!s.d) throw std::runtime_error(robot.path + ": mj_makeData failed");
  s.q.setZero(7 + nj);
  s.v.setZero(6 + nj);
  s.reference = model::ServoReference(nj);
  s.q_ref.setZero(nj);
  s.v_ref.setZero(nj);
  s.tau.setZero(nj);

  // Nominal posture: the description's, lifted or lowered so that the lowest contact point is at z = 0.
  Eigen::Map<Eigen::VectorXd>(s.d->qpos, m->nq) = built.nominal_q;
  mj_kinematics(m, s.d);
  double lowest = INFINITY;
  for (int id : s.contact_sites) lowest = std::min(lowest, s.d->site_xpos[3 * id + 2]);
  s.d->qpos[s.layout.base_qpos + 2] -= lowest;
  s.nominal_q.setZero(7 + nj);
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(6 + nj);
  to_frugal(s.layout, s.d->qpos, s.d->qvel, s.nominal_q, v0);
  reset_to_nominal();
}

Simulator::Simulator(Simulator&&) noexcept = default;
Simulator::~Simulator() = default;

int Simulator::nq() const { return impl_->layout.nq(); }
int Simulator::nv() const { return impl_->layout.nv(); }
int Simulator::nj() const { return impl_->layout.nj(); }

void Simulator::reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) {
  SimImpl& s = *impl_;
  check_vector(q, nq(), "reset: q");
  check_vector(v, nv(), "reset: v");
  const double qn = q.segment<4>(3).norm();
  if (std::abs(qn - 1) > 1e-6) invalid("reset: the base quaternion q[3:7] is not normalized (norm " + std::to_string(qn) + ")");
  mj_resetData(s.m, s.d);
  to_mujoco(s.layout, q, v, s.d->qpos, s.d->qvel);
  s.q = q;
  s.v = v;
  s.reference = model::ServoReference::hold(q.tail(nj()), v.tail(nj()), Eigen::VectorXd::Zero(nj()));
  s.reference_steps = 0;
  s.reference.sample(0, s.q_ref, s.v_ref);
  s.tau.setZero();
  s.fallen = false;
  mj_forward(s.m, s.d);
}

void Simulator::reset_to_nominal() { reset(impl_->nominal_q, Eigen::VectorXd::Zero(nv())); }

void Simulator::set_servo_reference(const model::ServoReference& reference) {
  SimImpl& s = *impl_;
  try {
    model::check(reference, nj());
  } catch (const std::invalid_argument& e) {
    invalid(std::string("set_servo_reference: ") + e.what());
  }
  s.reference = reference;
  s.reference_steps = 0;
  // A held reference is the same at every step: sampled once.
  if (s.reference.sampling == model::ServoReference::Sampling::Held) s.reference.sample(0, s.q_ref, s.v_ref);
}

const model::ServoReference& Simulator::servo_reference() const { return impl_->reference; }

void Simulator::add_push(const Push& push) {
  SimImpl& s = *impl_;
  if (!push.force_world_N.allFinite() || !std::isfinite(push.start_s) || !(push.duration_s >= 0) || !std::isfinite(push.duration_s))
    invalid("add_push: force, start and duration must be finite and the duration non-negative");
  const int body = push.body.empty() ? s.torso_body : mj_name2id(s.m, mjOBJ_BODY, push.body.c_str());
  if (body < 0) invalid("add_push: no body named \"" + push.body + "\"");
  s.pushes.push_back(push);
  s.push_body.push_back(body);
}

void Simulator::step() {
  SimImpl& s = *impl_;
  mjModel* m = s.m;
  mjData* d = s.d;
  const int nj = s.layout.nj();
  // Low-level servos on the state at the start of the step, with the reference at this instant of
  // the period: τ = clamp(kp e + kv ė + τ_ff, ±τ_max).
  if (s.reference.sampling == model::ServoReference::Sampling::ServoRate)
    s.reference.sample(static_cast<double>(s.reference_steps) * m->opt.timestep, s.q_ref, s.v_ref);
  ++s.reference_steps;
  const Eigen::VectorXd& tau_ff = s.reference.tau_ff;
  for (int j = 0; j < nj; ++j) {
    const double e = s.q_ref[j] - d->qpos[s.layout.joint_qpos[j]];
    const double de = s.v_ref[j] - d->qvel[s.layout.joint_qvel[j]];
    const double t = std::clamp(s.kp[j] * e + s.kv[j] * de + tau_ff[j], -s.torque_limit[j], s.torque_limit[j]);
    s.tau[j] = t;
    d->qfrc_applied[s.layout.joint_qvel[j]] = t;
  }
  // Pushes active during [start, start + duration): force at the body's center of mass.
  for (size_t i = 0; i < s.pushes.size(); ++i) {
    double* f = d->xfrc_applied + 6 * s.push_body[i];
    f[0] = f[1] = f[2] = 0;
  }
  for (size_t i = 0; i < s.pushes.size(); ++i) {
    const Push& p = s.pushes[i];
    if (d->time >= p.start_s && d->time < p.start_s + p.duration_s) {
      double* f = d->xfrc_applied + 6 * s.push_body[i];
      for (int k = 0; k < 3; ++k) f[k] += p.force_world_N[k];
    }
  }
  mj_step(m, d);
  to_frugal(s.layout, d->qpos, d->qvel, s.q, s.v);

  // Fallen: the base below the fall height, or the floor touching anything but a foot.
  if (s.q[2] < s.fall_height) s.fallen = true;  // the free joint's position is the base body's origin
  for (int c = 0; c < d->ncon && !s.fallen; ++c) {
    const int b1 = m->geom_bodyid[d->contact[c].geom1], b2 = m->geom_bodyid[d->contact[c].geom2];
    if ((b1 == 0 && !s.is_foot_body[b2]) || (b2 == 0 && !s.is_foot_body[b1])) s.fallen = true;
  }
}

double Simulator::time() const { return impl_->d->time; }
double Simulator::timestep() const { return impl_->m->opt.timestep; }
const Eigen::VectorXd& Simulator::q() const { return impl_->q; }
const Eigen::VectorXd& Simulator::v() const { return impl_->v; }
const Eigen::VectorXd& Simulator::applied_torque() const { return impl_->tau; }
const Eigen::VectorXd& Simulator::nominal_q() const { return impl_->nominal_q; }
bool Simulator::fallen() const { return impl_->fallen; }

std::vector<Eigen::Vector3d> Simulator::contact_points() const {
  // mj_step leaves positions of the state before its integration: recompute them for the measured q.
  mj_kinematics(impl_->m, impl_->d);
  std::vector<Eigen::Vector3d> out;
  out.reserve(impl_->contact_sites.size());
  for (int id : impl_->contact_sites) out.emplace_back(Eigen::Map<const Eigen::Vector3d>(impl_->d->site_xpos + 3 * id));
  return out;
}

Eigen::Vector3d Simulator::body_com(const std::string& body) const {
  const SimImpl& s = *impl_;
  const int id = body.empty() ? s.torso_body : mj_name2id(s.m, mjOBJ_BODY, body.c_str());
  if (id < 0) invalid("body_com: no body named \"" + body + "\"");
  mj_kinematics(s.m, s.d);  // as contact_points(): positions of the measured q
  return Eigen::Map<const Eigen::Vector3d>(s.d->xipos + 3 * id);
}

}  // namespace frugal::sim
