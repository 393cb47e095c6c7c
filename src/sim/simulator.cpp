#include "sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "model/mujoco_load.hpp"
#include "sim/sim_impl.hpp"

namespace frugal::sim {
namespace {

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument("frugal::sim::Simulator: " + what); }

void check_vector(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Index n, const char* name) {
  if (x.size() != n) invalid(std::string(name) + " has size " + std::to_string(x.size()) + ", expected " + std::to_string(n));
  if (!x.allFinite()) invalid(std::string(name) + " has a NaN or infinite entry");
}

int id_or_throw(const mjModel* m, mjtObj type, const std::string& name, const char* what, const std::string& file) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error(file + ": no " + what + " named \"" + name + "\"");
  return id;
}

// Warnings after which a step's state is not physics: MuJoCo resets a bad qpos/qvel/qacc/ctrl to
// qpos0 and carries on; a full buffer drops contacts or constraints.
constexpr int kInvalidatingWarnings[] = {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC,
                                         mjWARN_BADCTRL, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL};

// Upper bound of the explicit servo's stiffness per unit inertia that the semi-implicit Euler
// step integrates stably (both products must stay well below 2).
constexpr double kMaxServoStepRatio = 1.0;

}  // namespace

mjModel* load_mjcf(const model::RobotDescription& robot) {
  std::string error;
  mjModel* m = model::load_mjcf_locked(robot.mjcf_path, error);
  if (!m) throw std::runtime_error("cannot load MJCF " + robot.mjcf_path + ": " + error);
  return m;
}

Simulator::Simulator(const model::RobotDescription& robot, const Settings& settings) : impl_(std::make_unique<SimImpl>()) {
  if (!(settings.timestep_s > 0) || !std::isfinite(settings.timestep_s)) invalid("timestep_s must be positive");
  if (!(settings.friction > 0) || !std::isfinite(settings.friction)) invalid("friction must be positive");
  SimImpl& s = *impl_;
  s.robot = robot;
  s.m = load_mjcf(robot);
  mjModel* m = s.m;
  const std::string& file = robot.mjcf_path;
  m->opt.timestep = settings.timestep_s;

  // Floating base: the free joint of the base body.
  s.base_body = id_or_throw(m, mjOBJ_BODY, robot.base_body, "body", file);
  s.torso_body = id_or_throw(m, mjOBJ_BODY, robot.torso_body, "body", file);
  if (m->body_jntnum[s.base_body] != 1 || m->jnt_type[m->body_jntadr[s.base_body]] != mjJNT_FREE)
    throw std::runtime_error(file + ": base body \"" + robot.base_body + "\" must have exactly one free joint");
  const int free_joint = m->body_jntadr[s.base_body];
  s.layout.base_qpos = m->jnt_qposadr[free_joint];
  s.layout.base_qvel = m->jnt_dofadr[free_joint];

  // Actuated joints: every hinge joint in model order, each driven by one motor-type actuator
  // (gain = gear, no bias), so that ctrl·gear is exactly the servo torque.
  for (int jid = 0; jid < m->njnt; ++jid) {
    if (m->jnt_type[jid] == mjJNT_FREE) {
      if (jid != free_joint) throw std::runtime_error(file + ": only the base body may have a free joint");
      continue;
    }
    const char* jname = mj_id2name(m, mjOBJ_JOINT, jid);
    if (m->jnt_type[jid] != mjJNT_HINGE)
      throw std::runtime_error(file + ": joint \"" + (jname ? jname : "?") + "\" is not a hinge (frugal actuates hinges only)");
    int act = -1;
    for (int a = 0; a < m->nu; ++a)
      if (m->actuator_trntype[a] == mjTRN_JOINT && m->actuator_trnid[2 * a] == jid) act = a;
    const std::string name = jname ? jname : ("joint " + std::to_string(jid));
    if (act < 0) throw std::runtime_error(file + ": joint \"" + name + "\" has no actuator");
    if (m->actuator_gaintype[act] != mjGAIN_FIXED || m->actuator_biastype[act] != mjBIAS_NONE ||
        m->actuator_dyntype[act] != mjDYN_NONE || m->actuator_gear[6 * act] == 0 ||
        std::abs(m->actuator_gainprm[mjNGAIN * act] - 1) > 1e-12)
      throw std::runtime_error(file + ": actuator of joint \"" + name + "\" must be a <motor> (the servo is computed by frugal)");
    s.layout.joint_qpos.push_back(m->jnt_qposadr[jid]);
    s.layout.joint_qvel.push_back(m->jnt_dofadr[jid]);
    s.joint_actuator.push_back(act);
    s.actuator_gear.push_back(m->actuator_gear[6 * act]);
  }
  // Torque limits are enforced by the servo on the sum; MuJoCo must not clamp ctrl on its own.
  for (int a = 0; a < m->nu; ++a) m->actuator_ctrllimited[a] = 0;

  for (const auto& [group, names] : robot.joint_groups)  // a typo in robot.json must not go unnoticed
    for (const auto& name : names)
      if (mj_name2id(m, mjOBJ_JOINT, name.c_str()) < 0)
        throw std::runtime_error(robot.path + ": joint group \"" + group + "\" names joint \"" + name + "\", which " + file +
                                 " does not have");

  const int nj = s.layout.nj();
  s.kp.resize(nj);
  s.kv.resize(nj);
  s.torque_limit.resize(nj);
  for (int j = 0; j < nj; ++j) {
    const auto spec = robot.joint(mj_id2name(m, mjOBJ_JOINT, m->actuator_trnid[2 * s.joint_actuator[j]]));
    s.kp[j] = spec.kp;
    s.kv[j] = spec.kv;
    s.torque_limit[j] = spec.torque_limit;
  }

  // Contacts: the bodies holding the sole-corner sites are the feet.
  s.is_foot_body.assign(m->nbody, 0);
  for (const auto* list : {&robot.left_foot_contacts, &robot.right_foot_contacts})
    for (const auto& site : *list) {
      const int id = id_or_throw(m, mjOBJ_SITE, site, "site", file);
      s.contact_sites.push_back(id);
      s.is_foot_body[m->site_bodyid[id]] = 1;
    }
  for (int g = 0; g < m->ngeom; ++g)  // the simulated friction: floor (world geoms) and soles
    if (m->geom_bodyid[g] == 0 || (s.is_foot_body[m->geom_bodyid[g]] && m->geom_contype[g] != 0))
      m->geom_friction[3 * g] = settings.friction;
  s.fall_height = robot.fall_height_m;

  s.d = mj_makeData(m);
  if (!s.d) throw std::runtime_error(file + ": mj_makeData failed");
  s.q.setZero(7 + nj);
  s.v.setZero(6 + nj);
  s.q_ref.setZero(nj);
  s.v_ref.setZero(nj);
  s.tau_ff.setZero(nj);
  s.tau.setZero(nj);

  // Nominal posture: the keyframe, lifted or lowered so that the lowest sole corner is at z = 0.
  const int key = id_or_throw(m, mjOBJ_KEY, robot.nominal_keyframe, "keyframe", file);
  mj_resetDataKeyframe(m, s.d, key);
  mj_kinematics(m, s.d);
  double lowest = INFINITY;
  for (int id : s.contact_sites) lowest = std::min(lowest, s.d->site_xpos[3 * id + 2]);
  s.d->qpos[s.layout.base_qpos + 2] -= lowest;
  s.nominal_q.setZero(7 + nj);
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(6 + nj);
  to_frugal(s.layout, s.d->qpos, s.d->qvel, s.nominal_q, v0);

  // The servo is explicit: refuse gains that the time step cannot integrate (inertia at nominal,
  // armature included: the diagonal of M).
  mj_forward(m, s.d);
  for (int j = 0; j < nj; ++j) {
    const int dof = s.layout.joint_qvel[j];
    const double inertia = s.d->qM[m->dof_Madr[dof]];
    const double h = m->opt.timestep;
    if (s.kv[j] * h / inertia > kMaxServoStepRatio || s.kp[j] * h * h / inertia > kMaxServoStepRatio)
      invalid("servo of joint \"" + std::string(mj_id2name(m, mjOBJ_JOINT, m->actuator_trnid[2 * s.joint_actuator[j]])) +
              "\" (kp " + std::to_string(s.kp[j]) + ", kv " + std::to_string(s.kv[j]) + ") is too stiff for the time step " +
              std::to_string(h) + " s and its inertia " + std::to_string(inertia) + " kg·m² (add armature or reduce the step)");
  }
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
  s.q_ref = q.tail(nj());
  s.v_ref = v.tail(nj());
  s.tau_ff.setZero();
  s.tau.setZero();
  s.fallen = false;
  s.time = 0;
  s.divergence_warning = -1;
  s.divergence_info = 0;
  s.divergence_time = -1;
  mj_forward(s.m, s.d);
  for (mjWarningStat& w : s.d->warning) w = mjWarningStat{};  // what the state itself raised is not a step's
}

void Simulator::reset_to_nominal() { reset(impl_->nominal_q, Eigen::VectorXd::Zero(nv())); }

void Simulator::set_references(const Eigen::Ref<const Eigen::VectorXd>& q_ref, const Eigen::Ref<const Eigen::VectorXd>& v_ref) {
  check_vector(q_ref, nj(), "set_references: q_ref");
  check_vector(v_ref, nj(), "set_references: v_ref");
  impl_->q_ref = q_ref;
  impl_->v_ref = v_ref;
}

void Simulator::set_feedforward(const Eigen::Ref<const Eigen::VectorXd>& tau) {
  check_vector(tau, nj(), "set_feedforward: tau");
  impl_->tau_ff = tau;
}

void Simulator::add_push(const Push& push) {
  SimImpl& s = *impl_;
  if (!push.force_world_N.allFinite() || !std::isfinite(push.start_s) || !(push.duration_s >= 0) || !std::isfinite(push.duration_s))
    invalid("add_push: force, start and duration must be finite and the duration non-negative");
  const int body = push.body.empty() ? s.torso_body : mj_name2id(s.m, mjOBJ_BODY, push.body.c_str());
  if (body < 0) invalid("add_push: no body named \"" + push.body + "\"");
  s.pushes.push_back(push);
  s.push_body.push_back(body);
}

void Simulator::clear_pushes() {
  impl_->pushes.clear();
  impl_->push_body.clear();
  mju_zero(impl_->d->xfrc_applied, 6 * impl_->m->nbody);
}

void Simulator::step() {
  SimImpl& s = *impl_;
  mjModel* m = s.m;
  mjData* d = s.d;
  const int nj = s.layout.nj();
  // Low-level servos on the state at the start of the step: τ = clamp(kp e + kv ė + τ_ff, ±τ_max).
  for (int j = 0; j < nj; ++j) {
    const double e = s.q_ref[j] - d->qpos[s.layout.joint_qpos[j]];
    const double de = s.v_ref[j] - d->qvel[s.layout.joint_qvel[j]];
    const double t = std::clamp(s.kp[j] * e + s.kv[j] * de + s.tau_ff[j], -s.torque_limit[j], s.torque_limit[j]);
    s.tau[j] = t;
    d->ctrl[s.joint_actuator[j]] = t / s.actuator_gear[j];
  }
  // Pushes active during [start, start + duration): force at the body's center of mass.
  for (size_t i = 0; i < s.pushes.size(); ++i) {
    double* f = d->xfrc_applied + 6 * s.push_body[i];
    f[0] = f[1] = f[2] = 0;
  }
  for (size_t i = 0; i < s.pushes.size(); ++i) {
    const Push& p = s.pushes[i];
    if (s.time >= p.start_s && s.time < p.start_s + p.duration_s) {
      double* f = d->xfrc_applied + 6 * s.push_body[i];
      for (int k = 0; k < 3; ++k) f[k] += p.force_world_N[k];
    }
  }
  mj_step(m, d);
  s.time += m->opt.timestep;  // the same sum as mjData.time, but never reset behind our back
  to_frugal(s.layout, d->qpos, d->qvel, s.q, s.v);

  // MuJoCo's verdict on the step: after these warnings the state is not the robot's any more.
  if (s.divergence_warning < 0)
    for (const int w : kInvalidatingWarnings)
      if (d->warning[w].number > 0) {
        s.divergence_warning = w;
        s.divergence_info = d->warning[w].lastinfo;
        s.divergence_time = s.time;
        break;
      }

  // Fallen: the base below the fall height, or the floor touching anything but a foot.
  if (s.q[2] < s.fall_height) s.fallen = true;  // the free joint's position is the base body's origin
  for (int c = 0; c < d->ncon && !s.fallen; ++c) {
    const int b1 = m->geom_bodyid[d->contact[c].geom1], b2 = m->geom_bodyid[d->contact[c].geom2];
    if ((b1 == 0 && !s.is_foot_body[b2]) || (b2 == 0 && !s.is_foot_body[b1])) s.fallen = true;
  }
}

double Simulator::time() const { return impl_->time; }
double Simulator::timestep() const { return impl_->m->opt.timestep; }
const Eigen::VectorXd& Simulator::q() const { return impl_->q; }
const Eigen::VectorXd& Simulator::v() const { return impl_->v; }
const Eigen::VectorXd& Simulator::applied_torque() const { return impl_->tau; }
const Eigen::VectorXd& Simulator::nominal_q() const { return impl_->nominal_q; }
bool Simulator::fallen() const { return impl_->fallen; }
bool Simulator::diverged() const { return impl_->divergence_warning >= 0; }
double Simulator::divergence_time() const { return impl_->divergence_time; }

std::string Simulator::divergence() const {
  const std::string info = std::to_string(impl_->divergence_info);
  const std::string reset = " (MuJoCo reset the state)";
  switch (impl_->divergence_warning) {
    case mjWARN_BADQPOS: return "Nan, Inf or huge value in QPOS at DOF " + info + reset;
    case mjWARN_BADQVEL: return "Nan, Inf or huge value in QVEL at DOF " + info + reset;
    case mjWARN_BADQACC: return "Nan, Inf or huge value in QACC at DOF " + info + reset;
    case mjWARN_BADCTRL: return "Nan, Inf or huge value in CTRL at actuator " + info + reset;
    case mjWARN_CONTACTFULL: return "contact buffer full (nconmax " + info + "): contacts were dropped";
    case mjWARN_CNSTRFULL: return "constraint buffer full (njmax " + info + "): constraints were dropped";
    default: return "";
  }
}

std::vector<Eigen::Vector3d> Simulator::contact_points() const {
  // mj_step leaves positions of the state before its integration: recompute them for the measured q.
  mj_kinematics(impl_->m, impl_->d);
  std::vector<Eigen::Vector3d> out;
  out.reserve(impl_->contact_sites.size());
  for (int id : impl_->contact_sites) out.emplace_back(Eigen::Map<const Eigen::Vector3d>(impl_->d->site_xpos + 3 * id));
  return out;
}

}  // namespace frugal::sim
