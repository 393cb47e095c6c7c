// frugal::model on top of MuJoCo 2.2.2. See model.hpp for the conventions.
//
// compute_terms() runs only the smooth-dynamics stages the controller needs (no collision, no
// constraints, no actuation): mj_kinematics (bodies only: no geom is placed, and only the sites
// asked for), mj_comPos, mj_crb (+ mj_fullM), mj_comVel, mj_passive and mj_rne(flg_acc = 0). On top of MuJoCo's com-based quantities it computes, in
// O(nbody + nv):
//   - the CoM Jacobian from subtree masses (a dof moves its whole subtree rigidly), and
//   - the spatial accelerations of all bodies at v̇ = 0 without gravity (one forward pass over
//     cdof_dot·q̇), from which any point's drift J̇v follows in O(1).
// (2.2.2 has no mj_jacDot; this pass is what mj_rnePostConstraint does for cacc, minus the world's
// −g offset and the force recursion we do not need.)
#include "model/model.hpp"

#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "model/conventions.hpp"
#include "model/mujoco_impl.hpp"
#include "model/robot_build.hpp"

namespace frugal::model {
namespace {

template <class... Args>
std::string cat(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  return s.str();
}

using Vec3Map = Eigen::Map<const Eigen::Vector3d>;

void check_frame(const ModelImpl& mi, FrameId frame) {
  if (frame < 0 || frame >= mi.m->nsite)
    throw std::invalid_argument(cat("frugal::model: frame id ", frame, " out of range [0, ", mi.m->nsite, ")"));
}

void check_owner(const ModelImpl& mi, const DataImpl& di) {
  if (di.owner != &mi) throw std::invalid_argument("frugal::model: Data was made for a different Model");
}

// Origin of body b's com-based frame (MuJoCo expresses cdof, cvel, cacc at its root's subtree CoM).
Eigen::Vector3d c_origin(const mjModel* m, const mjData* d, int body) {
  return Vec3Map(d->subtree_com + 3 * m->body_rootid[body]);
}

// Classical acceleration of the point at r from the c-frame origin, rigidly attached to a body with
// spatial velocity cvel and spatial acceleration cacc (both [angular; linear] at the origin):
// a = a_lin + ω̇ × r + ω × (v_lin + ω × r).
Eigen::Vector3d point_acceleration(const double* cacc, const double* cvel, const Eigen::Vector3d& r) {
  const Vec3Map w(cvel), v(cvel + 3), dw(cacc), dv(cacc + 3);
  return dv + dw.cross(r) + w.cross(v + w.cross(r));
}

// Linear velocity of that point: v_lin + ω × r.
Eigen::Vector3d point_velocity_at(const double* cvel, const Eigen::Vector3d& r) {
  const Vec3Map w(cvel), v(cvel + 3);
  return v + w.cross(r);
}

// Calls f(i) for every dof i that moves body `body` (its own and its ancestors'), last to first:
// the same chain walk as mj_jac. A Jacobian's other columns are zero.
template <class F>
void for_each_chain_dof(const mjModel* m, int body, F&& f) {
  while (body > 0 && m->body_dofnum[body] == 0) body = m->body_parentid[body];  // welded bodies
  if (body <= 0) return;
  for (int i = m->body_dofadr[body] + m->body_dofnum[body] - 1; i >= 0; i = m->dof_parentid[i]) f(i);
}

// Quaternion exponential/logarithm for rotation vectors (radians), accurate down to zero angle.
Eigen::Quaterniond quat_exp(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  double c, s_over_theta;
  if (theta < 1e-6) {
    const double t2 = theta * theta;
    c = 1 - t2 / 8;
    s_over_theta = 0.5 - t2 / 48;
  } else {
    c = std::cos(0.5 * theta);
    s_over_theta = std::sin(0.5 * theta) / theta;
  }
  const Eigen::Vector3d xyz = s_over_theta * w;
  return Eigen::Quaterniond(c, xyz.x(), xyz.y(), xyz.z());
}

Eigen::Vector3d quat_log(Eigen::Quaterniond q) {  // q unit
  if (q.w() < 0) q.coeffs() = -q.coeffs();        // shortest rotation (angle ≤ π)
  const double n = q.vec().norm();
  if (n < 1e-12) return 2.0 * q.vec() / q.w();
  return (2.0 * std::atan2(n, q.w()) / n) * q.vec();
}

void check_quaternion(const Eigen::Ref<const Eigen::VectorXd>& q, const char* who) {
  const double n = q.segment<4>(3).norm();
  if (!(std::abs(n - 1) < 1e-3))
    throw std::invalid_argument(cat("frugal::model::", who, ": base quaternion q[3..6] has norm ", n,
                                    " (expected a unit quaternion (w, x, y, z))"));
}


}  // namespace

// ---------------------------------------------------------------------------------------------
// Model

Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;
Model::~Model() = default;

Model Model::load(const std::string& robot_description_path) {
  auto impl = std::make_unique<ModelImpl>();
  BuiltRobot built = load_and_build_robot(robot_description_path, &impl->description);
  impl->owned = std::move(built.m);
  impl->m = impl->owned.get();
  mjModel* m = impl->m;
  // The controller's model only does kinematics and smooth dynamics; contacts, actuators, the mimic
  // equalities and joint friction (all constraints of MuJoCo's solver) belong to the simulator.
  // Disabling them also keeps mj_inverse (used by the tests) to the smooth dynamics.
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_ACTUATION | mjDSBL_EQUALITY | mjDSBL_FRICTIONLOSS;
  impl->bodies_only = *m;
  impl->bodies_only.ngeom = 0;
  impl->bodies_only.nsite = 0;
  impl->joints = std::move(built.joints);
  impl->joint_mj_id = std::move(built.joint_mj_id);
  impl->servoed = std::move(built.servoed);
  impl->passive = std::move(built.passive);
  impl->mimic = std::move(built.mimic);
  impl->left_hand = built.left_hand;
  impl->right_hand = built.right_hand;
  impl->left_foot = built.left_foot;
  impl->torso = built.torso;
  impl->right_foot = built.right_foot;
  impl->left_contacts = std::move(built.left_contacts);
  impl->right_contacts = std::move(built.right_contacts);
  impl->contact_points = impl->left_contacts;
  impl->contact_points.insert(impl->contact_points.end(), impl->right_contacts.begin(), impl->right_contacts.end());
  impl->nominal_q = std::move(built.nominal_q);
  impl->total_mass = m->body_subtreemass[built.base_body];
  impl->gravity = Vec3Map(m->opt.gravity);
  Model model;
  model.impl_ = std::move(impl);
  return model;
}

const char* to_string(JointKind kind) {
  switch (kind) {
    case JointKind::servoed: return "servoed";
    case JointKind::passive: return "passive";
    case JointKind::mimic: return "mimic";
  }
  return "unknown";
}

int Model::nq() const { return impl_->m->nq; }
int Model::nv() const { return impl_->m->nv; }
int Model::nj() const { return static_cast<int>(impl_->joints.size()); }
const RobotDescription& Model::description() const { return impl_->description; }
const std::vector<Joint>& Model::joints() const { return impl_->joints; }
const std::vector<int>& Model::servoed_joints() const { return impl_->servoed; }
const std::vector<int>& Model::passive_joints() const { return impl_->passive; }
const std::vector<int>& Model::mimic_joints() const { return impl_->mimic; }
double Model::timestep() const { return impl_->m->opt.timestep; }

int Model::joint_index(std::string_view name) const {
  for (size_t j = 0; j < impl_->joints.size(); ++j)
    if (impl_->joints[j].name == name) return static_cast<int>(j);
  throw std::invalid_argument(cat("frugal::model: unknown joint '", name, "'"));
}

std::vector<int> Model::group(std::string_view group) const {
  const auto it = impl_->description.joint_groups.find(std::string(group));
  if (it == impl_->description.joint_groups.end())
    throw std::invalid_argument(cat("frugal::model: unknown joint group '", group, "' (robot description ",
                                    impl_->description.path, " has no such entry in \"joint_groups\")"));
  std::vector<int> out;
  out.reserve(it->second.size());
  for (const auto& n : it->second) out.push_back(joint_index(n));
  return out;
}

FrameId Model::frame(std::string_view site_name) const {
  const int id = mj_name2id(impl_->m, mjOBJ_SITE, std::string(site_name).c_str());
  if (id < 0) throw std::invalid_argument(cat("frugal::model: unknown frame (site of the compiled model) '", site_name, "'"));
  return id;
}

std::string Model::frame_name(FrameId frame) const {
  check_frame(*impl_, frame);
  const char* n = mj_id2name(impl_->m, mjOBJ_SITE, frame);
  return n ? n : "";
}

FrameId Model::left_hand() const { return impl_->left_hand; }
FrameId Model::right_hand() const { return impl_->right_hand; }
FrameId Model::left_foot() const { return impl_->left_foot; }
FrameId Model::torso() const { return impl_->torso; }
FrameId Model::right_foot() const { return impl_->right_foot; }
const std::vector<FrameId>& Model::contact_points() const { return impl_->contact_points; }
const std::vector<FrameId>& Model::left_foot_contacts() const { return impl_->left_contacts; }
const std::vector<FrameId>& Model::right_foot_contacts() const { return impl_->right_contacts; }
const Eigen::VectorXd& Model::nominal_q() const { return impl_->nominal_q; }
double Model::total_mass() const { return impl_->total_mass; }
Eigen::Vector3d Model::gravity() const { return impl_->gravity; }

// ---------------------------------------------------------------------------------------------
// Data

Data::Data(const Model& model) : impl_(std::make_unique<DataImpl>()) {
  const ModelImpl& mi = model.impl();
  impl_->owner = &mi;
  impl_->d = mj_makeData(mi.m);
  if (!impl_->d) throw std::runtime_error("frugal::model: mj_makeData failed");
  const int nv = mi.m->nv;
  M.setZero(nv, nv);
  h.setZero(nv);
  com.setZero();
  J_com.setZero(3, nv);
  com_drift.setZero();
  impl_->cacc_drift.setZero(mi.m->nbody, 6);
  // Results are valid from the start: the nominal posture at rest.
  compute_terms(model, *this, mi.nominal_q, Eigen::VectorXd::Zero(nv));
}

Data::Data(Data&&) noexcept = default;
Data::~Data() = default;

// ---------------------------------------------------------------------------------------------
// Per-step functions (no heap allocation)

void compute_terms(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& v) {
  compute_terms(model, data, q, v, TermSelection{});
}

void compute_terms(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& v, TermSelection parts) {
  const ModelImpl& mi = model.impl();
  DataImpl& di = data.impl();
  check_owner(mi, di);
  const mjModel* m = mi.m;
  mjData* d = di.d;
  const int nv = m->nv;
  if (q.size() != m->nq || v.size() != nv)
    throw std::invalid_argument(cat("frugal::model::compute_terms: q has size ", q.size(), " (expected ", m->nq,
                                    "), v has size ", v.size(), " (expected ", nv, ")"));
  if (!q.allFinite() || !v.allFinite())
    throw std::invalid_argument("frugal::model::compute_terms: q or v is not finite");
  check_quaternion(q, "compute_terms");
  if (parts.frames)
    for (FrameId i : *parts.frames) check_frame(mi, i);

  Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = q;
  Eigen::Map<Eigen::VectorXd>(d->qvel, nv) = v;

  // xpos, xmat, xipos, xanchor, xaxis; then the sites' poses as mj_kinematics would place them.
  mj_kinematics(&mi.bodies_only, d);
  const auto place_site = [&](int i) {
    mj_local2Global(d, d->site_xpos + 3 * i, d->site_xmat + 9 * i, m->site_pos + 3 * i, m->site_quat + 4 * i,
                    m->site_bodyid[i], m->site_sameframe[i]);
  };
  if (parts.frames) {
    for (FrameId i : *parts.frames) place_site(i);
  } else {
    for (int i = 0; i < m->nsite; ++i) place_site(i);
  }
  mj_comPos(m, d);      // subtree_com, cinert, cdof
  if (parts.mass_matrix) {
    mj_crb(m, d);       // qM (with armature)
    // M is symmetric, so MuJoCo's row-major dense layout is also the column-major one.
    mj_fullM(m, data.M.data(), d->qM);
  }
  mj_comVel(m, d);      // cvel, cdof_dot
  if (parts.bias_forces) {
    mj_passive(m, d);   // qfrc_passive: joint damping and springs
    mj_rne(m, d, 0, data.h.data());  // C(q,v)v + g(q)
    data.h -= Eigen::Map<const Eigen::VectorXd>(d->qfrc_passive, nv);
  }

  const int base = m->jnt_bodyid[0];
  const double mass = m->body_subtreemass[base];
  data.com = Vec3Map(d->subtree_com + 3 * base);

  // CoM Jacobian: dof i moves the subtree of its body rigidly, so its column is the velocity of
  // that subtree's CoM per unit q̇_i, weighted by the subtree's share of the mass.
  for (int i = 0; i < nv; ++i) {
    const int b = m->dof_bodyid[i];
    const Eigen::Vector3d r = Vec3Map(d->subtree_com + 3 * b) - c_origin(m, d, b);
    const Vec3Map ang(d->cdof + 6 * i), lin(d->cdof + 6 * i + 3);
    data.J_com.col(i) = (m->body_subtreemass[b] / mass) * (lin + ang.cross(r));
  }

  // Spatial accelerations at v̇ = 0 without gravity: a_b = a_parent + Σ_dof cdof_dot·q̇.
  auto& cacc = di.cacc_drift;
  cacc.row(0).setZero();
  for (int b = 1; b < m->nbody; ++b) {
    cacc.row(b) = cacc.row(m->body_parentid[b]);
    for (int k = 0; k < m->body_dofnum[b]; ++k) {
      const int i = m->body_dofadr[b] + k;
      cacc.row(b) += Eigen::Map<const Eigen::Matrix<double, 1, 6>>(d->cdof_dot + 6 * i) * d->qvel[i];
    }
  }

  // CoM drift: mass-weighted classical accelerations of the body CoMs.
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_rootid[b] != base || m->body_mass[b] == 0) continue;
    const Eigen::Vector3d r = Vec3Map(d->xipos + 3 * b) - c_origin(m, d, b);
    acc += m->body_mass[b] * point_acceleration(cacc.row(b).data(), d->cvel + 6 * b, r);
  }
  data.com_drift = acc / mass;
}

Pose frame_pose(const Model& model, const Data& data, FrameId frame) {
  const ModelImpl& mi = model.impl();
  check_owner(mi, data.impl());
  check_frame(mi, frame);
  const mjData* d = data.impl().d;
  Pose pose;
  pose.R = rotation_from_rowmajor(d->site_xmat + 9 * frame);
  pose.p = Vec3Map(d->site_xpos + 3 * frame);
  return pose;
}

namespace {
// The chain walk both Jacobians share: checks, then write(i, ang, lin_at_site) for every dof i
// that moves the frame's body (all other columns are zero). `what` names the caller in errors.
template <typename Jac, typename Write>
void site_jacobian(const Model& model, Data& data, FrameId frame, Jac& J, const char* what, Write write) {
  const ModelImpl& mi = model.impl();
  check_owner(mi, data.impl());
  check_frame(mi, frame);
  if (J.cols() != mi.m->nv)
    throw std::invalid_argument(cat("frugal::model::", what, ": J has ", J.cols(), " columns (expected ", mi.m->nv, ")"));
  const mjData* d = data.impl().d;
  const int body = mi.m->site_bodyid[frame];
  const Eigen::Vector3d offset = Vec3Map(d->site_xpos + 3 * frame) - c_origin(mi.m, d, body);
  J.setZero();
  for_each_chain_dof(mi.m, body, [&](int i) {
    const Vec3Map ang(d->cdof + 6 * i), lin(d->cdof + 6 * i + 3);
    write(i, ang, lin + ang.cross(offset));
  });
}
}  // namespace

void frame_jacobian(const Model& model, Data& data, FrameId frame, Eigen::Ref<Matrix6X> J) {
  site_jacobian(model, data, frame, J, "frame_jacobian", [&](int i, const auto& ang, const Eigen::Vector3d& lin) {
    J.col(i).head<3>() = lin;
    J.col(i).tail<3>() = ang;
  });
}

void point_jacobian(const Model& model, Data& data, FrameId frame, Eigen::Ref<Matrix3X> J) {
  site_jacobian(model, data, frame, J, "point_jacobian",
                [&](int i, const auto&, const Eigen::Vector3d& lin) { J.col(i) = lin; });
}

Vector6 frame_velocity(const Model& model, Data& data, FrameId frame) {
  const ModelImpl& mi = model.impl();
  check_owner(mi, data.impl());
  check_frame(mi, frame);
  const mjModel* m = mi.m;
  const mjData* d = data.impl().d;
  const int b = m->site_bodyid[frame];
  const Eigen::Vector3d r = Vec3Map(d->site_xpos + 3 * frame) - c_origin(m, d, b);
  Vector6 out;
  out << point_velocity_at(d->cvel + 6 * b, r), Vec3Map(d->cvel + 6 * b);
  return out;
}

Vector6 frame_drift(const Model& model, Data& data, FrameId frame) {
  const ModelImpl& mi = model.impl();
  check_owner(mi, data.impl());
  check_frame(mi, frame);
  const mjModel* m = mi.m;
  const DataImpl& di = data.impl();
  const mjData* d = di.d;
  const int b = m->site_bodyid[frame];
  const Eigen::Vector3d r = Vec3Map(d->site_xpos + 3 * frame) - c_origin(m, d, b);
  Vector6 out;
  out << point_acceleration(di.cacc_drift.row(b).data(), d->cvel + 6 * b, r), di.cacc_drift.row(b).head<3>().transpose();
  return out;
}

Eigen::Vector3d point_velocity(const Model& model, Data& data, FrameId frame) {
  return frame_velocity(model, data, frame).head<3>();
}

Eigen::Vector3d point_drift(const Model& model, Data& data, FrameId frame) {
  const ModelImpl& mi = model.impl();
  check_owner(mi, data.impl());
  check_frame(mi, frame);
  const mjModel* m = mi.m;
  const DataImpl& di = data.impl();
  const mjData* d = di.d;
  const int b = m->site_bodyid[frame];
  const Eigen::Vector3d r = Vec3Map(d->site_xpos + 3 * frame) - c_origin(m, d, b);
  return point_acceleration(di.cacc_drift.row(b).data(), d->cvel + 6 * b, r);
}

void joint_positions(const Model& model, const Data& data, Eigen::Ref<Matrix3X> out) {
  const ModelImpl& mi = model.impl();
  check_owner(mi, data.impl());
  const int nj = static_cast<int>(mi.joints.size());
  if (out.cols() != nj)
    throw std::invalid_argument(cat("frugal::model::joint_positions: out has ", out.cols(), " columns (expected ", nj, ")"));
  const mjData* d = data.impl().d;
  for (int j = 0; j < nj; ++j) out.col(j) = Vec3Map(d->xanchor + 3 * mi.joint_mj_id[j]);
}

// ---------------------------------------------------------------------------------------------
// Configuration space

void integrate(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q0,
               const Eigen::Ref<const Eigen::VectorXd>& v, double dt, Eigen::Ref<Eigen::VectorXd> q1) {
  const int nq = model.nq(), nv = model.nv();
  if (q0.size() != nq || v.size() != nv || q1.size() != nq)
    throw std::invalid_argument(cat("frugal::model::integrate: sizes q0 ", q0.size(), ", v ", v.size(), ", q1 ", q1.size(),
                                    " (expected ", nq, ", ", nv, ", ", nq, ")"));
  if (!std::isfinite(dt) || !q0.allFinite() || !v.allFinite())
    throw std::invalid_argument("frugal::model::integrate: q0, v or dt is not finite");
  check_quaternion(q0, "integrate");
  // Read all of q0's base before writing q1 (they may alias).
  const Eigen::Vector3d p = q0.head<3>() + dt * v.head<3>();  // v_base is in the world frame
  // ω_base is in the base frame, so the increment multiplies on the right.
  const Eigen::Quaterniond quat = (base_quaternion(q0).normalized() * quat_exp(dt * v.segment<3>(3))).normalized();
  q1.head<3>() = p;
  quat_to_wxyz(quat, q1.data() + 3);
  q1.tail(nq - 7) = q0.tail(nq - 7) + dt * v.tail(nv - 6);
}

void difference(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q0,
                const Eigen::Ref<const Eigen::VectorXd>& q1, double dt, Eigen::Ref<Eigen::VectorXd> v) {
  const int nq = model.nq(), nv = model.nv();
  if (q0.size() != nq || q1.size() != nq || v.size() != nv)
    throw std::invalid_argument(cat("frugal::model::difference: sizes q0 ", q0.size(), ", q1 ", q1.size(), ", v ", v.size(),
                                    " (expected ", nq, ", ", nq, ", ", nv, ")"));
  if (!std::isfinite(dt) || dt == 0 || !q0.allFinite() || !q1.allFinite())
    throw std::invalid_argument("frugal::model::difference: q0, q1 not finite or dt not finite and nonzero");
  check_quaternion(q0, "difference");
  check_quaternion(q1, "difference");
  const Eigen::Vector3d v_lin = (q1.head<3>() - q0.head<3>()) / dt;
  const Eigen::Vector3d w = quat_log(base_quaternion(q0).normalized().conjugate() * base_quaternion(q1).normalized()) / dt;
  v.head<3>() = v_lin;
  v.segment<3>(3) = w;
  v.tail(nv - 6) = (q1.tail(nq - 7) - q0.tail(nq - 7)) / dt;
}

Eigen::Vector3d log3(const Eigen::Matrix3d& R) { return quat_log(Eigen::Quaterniond(R).normalized()); }

Eigen::Matrix3d exp3(const Eigen::Vector3d& w) { return quat_exp(w).normalized().toRotationMatrix(); }

}  // namespace frugal::model
