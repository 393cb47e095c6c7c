#include "control/controller.hpp"

#include <algorithm>
#include <chrono>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/qp_problem.hpp"
#include "control/servo_integrator.hpp"

namespace frugal::control {
namespace {

using Clock = std::chrono::steady_clock;

double microseconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

// Laps of the steady clock into the fields of StageTimes when stage timing is on; a branch otherwise.
class StageClock {
 public:
  StageClock(bool on, Clock::time_point start) : on_(on), last_(start) {}
  void lap(double& into) {
    if (on_) lap_at(Clock::now(), into);
  }
  void lap_at(Clock::time_point now, double& into) {
    if (!on_) return;
    into = microseconds(last_, now);
    last_ = now;
  }

 private:
  bool on_;
  Clock::time_point last_;
};

[[noreturn]] void invalid(const std::string& message) { throw std::invalid_argument("frugal::control: " + message); }

const ControllerConfig& validated(const ControllerConfig& config, const model::Model& model) {
  const std::vector<ConfigProblem> problems = config_problems(config, model);
  if (!problems.empty()) invalid("invalid configuration: " + describe(problems));
  return config;
}

std::vector<FrameTask> make_frame_tasks(const model::Model& model, const ControllerConfig& c) {
  std::vector<FrameTask> tasks;
  tasks.emplace_back(model, c.hand);
  for (const FrameTaskConfig& f : c.frame_tasks) tasks.emplace_back(model, f);
  return tasks;
}

}  // namespace

struct ControllerImpl {
  const model::Model& model;
  ControllerConfig config;
  double dt;  // control period [s]
  model::Data data;
  // The QP's joint coordinates (mimic joints eliminated or constrained; the identity without them).
  JointCoordinates coordinates;

  // The lists the QP is built from, in the QP's order (layout.hpp).
  std::vector<Contact> contacts;
  std::vector<FrameTask> frame_tasks;
  ComTask com;
  PostureTask posture;
  ForceRegularization forces;
  FloatingBaseDynamics dynamics;
  MimicCoupling mimic;
  std::vector<ContactAcceleration> contact_acceleration;  // [k] holds contacts[k]
  std::vector<FrictionPyramids> friction;                 // [k] bounds contacts[k]'s forces
  JointAccelerationLimits joint_limits;
  TorqueLimits torque_limits;
  Layout layout;
  // The frames compute_terms places (model::TermSelection::frames): every period the frame tasks'
  // and the contacts' (their PD targets), at a refresh also the contact points (the wrench maps).
  std::vector<model::FrameId> period_frames, refresh_frames;

  // The QP and the objective's terms it is stacked from. R and the weights are frozen with C
  // between refreshes; the targets follow the state.
  QpProblem qp;
  Eigen::MatrixXd R, WR;            // dense task rows (dense_rows × the QP's accelerations), W R
  Eigen::MatrixXd R_model;          // the same in the model's v, when mimic joints are eliminated
  Eigen::VectorXd W, s, Ws;         // their weights, targets, W ∘ s
  Eigen::VectorXd w_diag, s_diag;   // diagonal terms over x: weights, targets
  // The equations of motion in the QP's coordinates, Tᵀ M T_qp and Tᵀ h (joint_coordinates.hpp),
  // when they differ from the model's M and h.
  Eigen::MatrixXd M_reduced, M_rows;  // M_rows: Tᵀ M (reduced_nv × nv of the model), eliminate only
  Eigen::VectorXd h_reduced;

  qp::Solver solver;
  std::vector<qp::ActiveConstraint> warm;
  bool have_warm = false;
  bool force_refresh = true;
  bool stage_timing = false;

  // Levers (docs/levers.md). The solver's settings with the iteration cap applied; the state trigger's
  // reference: the configuration, M and the contacts' activity at the last refresh.
  qp::Settings capped_settings;
  long last_refresh = 0;
  Eigen::VectorXd q_refresh, dq, M_dq;  // nq; the model's nv; nv − 3 (base orientation and joints)
  Eigen::MatrixXd M_refresh;
  std::vector<char> active_at_refresh;

  ServoIntegrator servo;
  Eigen::VectorXd x_good;             // n: the last good solution
  Eigen::VectorXd tau_good;           // nj: the last good feed-forward torque
  Eigen::VectorXd tau_rows;           // the torque rows' τ (joints with a torque)
  std::mt19937_64 rng;
  StepOutput out;

  ControllerImpl(const model::Model& m, const ControllerConfig& c, std::vector<ContactSpec> specs)
      : model(m),
        config(validated(c, m)),
        dt(1.0 / c.control_frequency_hz),
        data(m),
        coordinates(m, c.mimic_joints),
        frame_tasks(make_frame_tasks(m, c)),
        com(c.com),
        posture(m, coordinates, c.posture),
        forces(m, c.force_regularization),
        mimic(coordinates),
        joint_limits(m, coordinates, c.joint_limits, dt),
        torque_limits(m, coordinates, c.torque_limits, c.joint_limits.damper_security_rad),
        servo(m, c.servo, dt) {
    for (ContactSpec& spec : specs) {
      contacts.emplace_back(m, std::move(spec), &coordinates);
      contact_acceleration.emplace_back(c.contact_acceleration);
      friction.emplace_back(c.friction);
    }
    place();
    list_frames();
    const int n = layout.n, rows = layout.m;
    qp.resize(n, rows);
    R = Eigen::MatrixXd::Zero(layout.dense_rows, layout.nv);
    WR = R;
    if (coordinates.eliminated()) R_model = Eigen::MatrixXd::Zero(layout.dense_rows, model.nv());
    if (!coordinates.identity()) {
      M_reduced = Eigen::MatrixXd::Zero(coordinates.reduced_nv(), layout.nv);
      h_reduced = Eigen::VectorXd::Zero(coordinates.reduced_nv());
    }
    if (coordinates.eliminated()) M_rows = Eigen::MatrixXd::Zero(coordinates.reduced_nv(), model.nv());
    W = s = Ws = Eigen::VectorXd::Zero(layout.dense_rows);
    w_diag = s_diag = Eigen::VectorXd::Zero(n);
    solver.setup(n, rows, c.qp);
    capped_settings = c.qp;
    if (c.refresh_trigger == RefreshTrigger::State) {
      q_refresh = m.nominal_q();
      dq = Eigen::VectorXd::Zero(m.nv());
      M_dq = Eigen::VectorXd::Zero(m.nv() - 3);
      M_refresh = Eigen::MatrixXd::Zero(m.nv(), m.nv());
    }
    active_at_refresh.assign(contacts.size(), 1);
    warm.reserve(static_cast<std::size_t>(n + rows));
    x_good = Eigen::VectorXd::Zero(n);
    tau_good = Eigen::VectorXd::Zero(model.nj());
    tau_rows = Eigen::VectorXd::Zero(torque_limits.rows().size);
  }

  // The layout, from the lists: each task and constraint gets its slot, in the order of layout.hpp.
  void place() {
    layout.nv = coordinates.nv();
    layout.nj = coordinates.nj();
    layout.accelerations = {0, layout.nv};
    layout.joint_accelerations = {Layout::kBaseDofs, layout.nj};
    int x = layout.nv;
    for (Contact& c : contacts) {
      c.place({x, Layout::kForceDim * c.point_count()});
      x += c.forces().size;
    }
    layout.forces = {layout.nv, x - layout.nv};
    layout.n = x;
    posture.place(layout.joint_accelerations);
    joint_limits.place(layout.joint_accelerations);
    forces.place(layout.forces);

    int row = 0;
    const auto take = [&row](int size) { const Slot slot{row, size}; row += size; return slot; };
    dynamics.place(take(FloatingBaseDynamics::kRows));
    mimic.place(take(mimic.row_count()));
    for (ContactAcceleration& ca : contact_acceleration) ca.place(take(ContactAcceleration::kRows));
    for (std::size_t k = 0; k < friction.size(); ++k) friction[k].place(take(FrictionPyramids::row_count(contacts[k])));
    torque_limits.place(take(static_cast<int>(torque_limits.joints().size())));
    layout.m = row;

    int dense = 0;
    for (FrameTask& t : frame_tasks) {
      t.place({dense, FrameTask::kRows});
      dense += FrameTask::kRows;
    }
    com.place({dense, ComTask::kRows});
    layout.dense_rows = dense + ComTask::kRows;
  }

  void list_frames() {
    const auto add = [](std::vector<model::FrameId>& list, model::FrameId f) {
      if (std::find(list.begin(), list.end(), f) == list.end()) list.push_back(f);
    };
    for (const FrameTask& t : frame_tasks) add(period_frames, t.frame());
    for (const Contact& c : contacts) add(period_frames, c.frame());
    refresh_frames = period_frames;
    for (const Contact& c : contacts)
      for (model::FrameId p : c.points()) add(refresh_frames, p);
    std::sort(period_frames.begin(), period_frames.end());
    std::sort(refresh_frames.begin(), refresh_frames.end());
  }

  void check_state(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) const {
    // Messages are built only on failure: step() must not allocate.
    if (q.size() != model.nq()) invalid("q has size " + std::to_string(q.size()) + ", expected " + std::to_string(model.nq()));
    if (v.size() != model.nv()) invalid("v has size " + std::to_string(v.size()) + ", expected " + std::to_string(model.nv()));
    if (!q.allFinite() || !v.allFinite()) invalid("the measured state contains NaN or Inf");
  }

  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) {
    check_state(q, v);
    model::compute_terms(model, data, q, v);
    for (FrameTask& t : frame_tasks) t.hold(model, data);
    com.hold(data);
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      contacts[k].set_active(true);
      contact_acceleration[k].hold(model, data, contacts[k]);
    }
    x_good.setZero();
    forces.update_targets(contacts, x_good.segment(layout.forces.offset, layout.forces.size));
    tau_good.setZero();
    have_warm = false;
    force_refresh = true;
    last_refresh = 0;
    rng.seed(config.seed);
    out = StepOutput{};
    servo.reset(q, v, out.servo);
    out.qdd = Eigen::VectorXd::Zero(model.nv());
    out.x = x_good;
  }

  template <class Vector>
  static auto segment(Vector& x, Slot slot) {
    return x.segment(slot.offset, slot.size);
  }
  static auto rows(Eigen::MatrixXd& M, Slot slot) { return M.middleRows(slot.offset, slot.size); }

  // The equations of motion in the QP's coordinates: the model's M and h, or Tᵀ M T_qp and Tᵀ h.
  const Eigen::MatrixXd& M_qp() const { return coordinates.identity() ? data.M : M_reduced; }
  const Eigen::VectorXd& h_qp() const { return coordinates.identity() ? data.h : h_reduced; }

  // Matrix part of every task and constraint, at the state in data: R, its weights, G and C.
  // Frozen until the next refresh.
  void assemble_matrices() {
    const int nv = layout.nv;
    Eigen::MatrixXd& R_tasks = coordinates.eliminated() ? R_model : R;  // the tasks write the model's v
    for (const FrameTask& t : frame_tasks) t.update_rows(model, data, rows(R_tasks, t.rows()), segment(W, t.rows()));
    com.update_rows(data, rows(R_tasks, com.rows()), segment(W, com.rows()));
    if (coordinates.eliminated()) coordinates.to_variables(R_model, R);
    for (Contact& c : contacts) c.update_jacobians(model, data);
    if (coordinates.eliminated()) {
      // Tᵀ M T: the rows into the columns' storage first (M_reduced is reduced_nv × nv, square here).
      coordinates.to_reduced_rows(data.M, M_rows);
      coordinates.to_variables(M_rows, M_reduced);
    } else if (!coordinates.identity()) {
      coordinates.to_reduced_rows(data.M, M_reduced);
    }

    // G = RᵀWR on v̇ plus the diagonal terms (the forces' block has nothing else).
    WR.noalias() = W.asDiagonal() * R;
    qp.G.topLeftCorner(nv, nv).noalias() = R.transpose() * WR;
    posture.update_weights(segment(w_diag, posture.variables()));
    forces.update_weights(segment(w_diag, forces.variables()));
    qp.G.diagonal().tail(layout.n - nv).setZero();
    for (Slot slot : {posture.variables(), forces.variables()})
      qp.G.diagonal().segment(slot.offset, slot.size) += segment(w_diag, slot);

    dynamics.update_rows(M_qp(), contacts, rows(qp.C, dynamics.rows()));
    mimic.update_rows(rows(qp.C, mimic.rows()));
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      contact_acceleration[k].update_rows(contacts[k], rows(qp.C, contact_acceleration[k].rows()));
      friction[k].update_rows(contacts[k], rows(qp.C, friction[k].rows()));
    }
    torque_limits.update_rows(M_qp(), contacts, rows(qp.C, torque_limits.rows()));
  }

  // Vector part of every task and constraint: a, l, u, xl, xu from the current state and targets,
  // consistent with the (possibly frozen) R, weights and C. In three parts (step() times them
  // apart): the tasks' targets, a, the constraints' bounds.
  void update_task_targets(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) {
    for (const FrameTask& t : frame_tasks) t.update_targets(model, data, segment(s, t.rows()));
    com.update_targets(data, v, segment(s, com.rows()));
    posture.update_targets(model, q, v, segment(s_diag, posture.variables()));
    forces.update_targets(contacts, segment(s_diag, forces.variables()));
  }

  void update_objective_vector() {
    const int nv = layout.nv;
    Ws = W.cwiseProduct(s);
    qp.a.head(nv).noalias() = -R.transpose() * Ws;
    qp.a.tail(layout.n - nv).setZero();
    for (Slot slot : {posture.variables(), forces.variables()})
      segment(qp.a, slot) -= segment(w_diag, slot).cwiseProduct(segment(s_diag, slot));
  }

  void update_bounds(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) {
    if (!coordinates.identity()) coordinates.to_reduced_vector(data.h, h_reduced);
    dynamics.update_bounds(h_qp(), segment(qp.l, dynamics.rows()), segment(qp.u, dynamics.rows()));
    mimic.update_bounds(segment(qp.l, mimic.rows()), segment(qp.u, mimic.rows()));
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      const Slot acc = contact_acceleration[k].rows(), fr = friction[k].rows(), f = contacts[k].forces();
      contact_acceleration[k].update_bounds(model, data, contacts[k], segment(qp.l, acc), segment(qp.u, acc));
      friction[k].update_bounds(contacts[k], segment(qp.l, fr), segment(qp.u, fr), segment(qp.xl, f), segment(qp.xu, f));
    }
    torque_limits.update_bounds(h_qp(), q, segment(qp.l, torque_limits.rows()), segment(qp.u, torque_limits.rows()));
    joint_limits.update_bounds(q, v, segment(qp.xl, joint_limits.variables()), segment(qp.xu, joint_limits.variables()));
  }

  // Whether this period refreshes G and C: when asked to, or by the configured trigger.
  bool refresh_due(const Eigen::Ref<const Eigen::VectorXd>& q) {
    if (force_refresh) return true;
    if (config.refresh_trigger == RefreshTrigger::Period) return out.period % config.update_ratio == 0;
    if (out.period - last_refresh >= config.update_ratio) return true;
    for (std::size_t k = 0; k < contacts.size(); ++k)
      if ((contacts[k].active() ? 1 : 0) != active_at_refresh[k]) return true;
    // G and C depend on q only through the base orientation and the joints (world-frame Jacobians
    // and M do not change with the base's position): their change in M's metric.
    model::difference(model, q_refresh, q, 1.0, dq);
    const int k = model.nv() - 3;
    M_dq.noalias() = M_refresh.bottomRightCorner(k, k).selfadjointView<Eigen::Lower>() * dq.tail(k);
    return dq.tail(k).dot(M_dq) > config.refresh_threshold * config.refresh_threshold;
  }

  void remember_refresh(const Eigen::Ref<const Eigen::VectorXd>& q) {
    last_refresh = out.period;
    ++out.refreshes;
    if (config.refresh_trigger != RefreshTrigger::State) return;
    q_refresh = q;
    M_refresh = data.M;
    for (std::size_t k = 0; k < contacts.size(); ++k) active_at_refresh[k] = contacts[k].active() ? 1 : 0;
  }

  // Equality rows and fixed variables of this period's QP: what a solve from an empty set adds first.
  int equality_count() const {
    return static_cast<int>((qp.l.array() == qp.u.array()).count() + (qp.xl.array() == qp.xu.array()).count());
  }
  int equalities_in_set() const {
    int n = 0;
    for (const qp::ActiveConstraint& a : solver.active_set()) n += a.side == qp::ActiveConstraint::Side::Equal ? 1 : 0;
    return n;
  }
  void set_cap(int changes) {
    const int cap = std::min(config.qp.max_iterations, changes);
    if (capped_settings.max_iterations == cap) return;
    capped_settings.max_iterations = cap;
    solver.update_settings(capped_settings);
  }

  // The solve, with the iteration cap when there is one: k changes beyond the equalities. A solve
  // from an empty set (cold, or after a refresh) adds the equalities first and they count, so it gets
  // E + k; a warm one under a frozen factorization has them in its set already and gets k. Should
  // such a capped solve have restarted from an empty set (the solver rebuilds its state now and
  // then) and left an equality out, it is done again cold with E + k.
  QpOutcome solve_qp(bool refresh, const std::vector<qp::ActiveConstraint>* warm_set) {
    if (config.iteration_cap == 0) return solve(solver, qp, refresh, warm_set);
    const int equalities = equality_count();
    const bool from_empty = refresh || warm_set == nullptr;
    set_cap(from_empty ? equalities + config.iteration_cap : config.iteration_cap);
    QpOutcome o = solve(solver, qp, refresh, warm_set);
    if (o.status == qp::Status::MaxIterations && !from_empty && equalities_in_set() < equalities) {
      set_cap(equalities + config.iteration_cap);
      const int before = o.iterations;
      o = solve(solver, qp, false, nullptr);
      o.iterations += before;
    }
    return o;
  }

  const StepOutput& step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) {
    const Clock::time_point t0 = Clock::now();
    StageClock clock(stage_timing, t0);
    StageTimes& stages = out.stages;
    check_state(q, v);
    const int nv = layout.nv, nj = layout.nj;
    const bool refresh = refresh_due(q);
    clock.lap(stages.refresh_check);
    // M enters only G and C; h the bounds (docs/levers.md).
    const model::TermSelection parts{refresh || config.model_terms == ModelTerms::EveryPeriod,
                                     refresh || out.period % config.bias_update_ratio == 0,
                                     refresh ? &refresh_frames : &period_frames};
    model::compute_terms(model, data, q, v, parts);
    clock.lap(stages.model_terms);
    const std::vector<int>& variable_joints = coordinates.variable_joints();

    if (refresh) {
      assemble_matrices();
      remember_refresh(q);
    }
    clock.lap(stages.matrices);
    update_task_targets(q, v);
    clock.lap(stages.task_targets);
    update_objective_vector();
    clock.lap(stages.objective);
    update_bounds(q, v);

    // Solve (timed: the factorization when refreshed, and the solve).
    const Clock::time_point ts = Clock::now();
    clock.lap_at(ts, stages.bounds);
    const QpOutcome qp_out = solve_qp(refresh, config.warm_start && have_warm ? &warm : nullptr);
    const Clock::time_point te = Clock::now();
    clock.lap_at(te, stages.solve);
    force_refresh = !qp_out.factorized;

    out.status = qp_out.status;
    out.refactorized = refresh;
    out.qp_iterations = qp_out.iterations;
    const bool finite = solver.x().allFinite();
    out.qp_capped = config.iteration_cap > 0 && qp_out.status == qp::Status::MaxIterations && finite;
    out.qp_capped_count += out.qp_capped ? 1 : 0;
    out.qp_failed = (qp_out.status != qp::Status::Optimal && !out.qp_capped) || !finite;
    if (!out.qp_failed) {
      out.x = solver.x();
      x_good = out.x;
      if (config.warm_start) {
        warm.assign(solver.active_set().begin(), solver.active_set().end());
        have_warm = true;
      }
    } else {
      // Defined fallback (docs/controller.md): bring the joints' reference velocity to rest within this
      // period (v̇_j = −q̇0_j/dt), base acceleration 0, keep the last good contact forces.
      ++out.qp_failures;
      have_warm = false;
      out.x.head(nv).setZero();
      for (int j = 0; j < nj; ++j)
        out.x[layout.joint_accelerations.offset + j] = -servo.start_velocity(variable_joints[static_cast<std::size_t>(j)], v) / dt;
      segment(out.x, layout.forces) = segment(x_good, layout.forces);
    }
    if (config.noise > 0) {
      std::uniform_real_distribution<double> noise(-config.noise, config.noise);
      for (int i = 0; i < out.x.size(); ++i) out.x[i] += noise(rng);
    }
    coordinates.to_model(out.x.head(nv), out.qdd);
    clock.lap(stages.result);

    // Feed-forward torque from eq. (12), with the same (possibly frozen) rows the QP bounded; none
    // for mimic followers (they have no motor).
    if (config.servo.feedforward_torque) {
      if (coordinates.identity()) {
        torque_limits.joint_torques(rows(qp.C, torque_limits.rows()), out.x, h_qp(), out.servo.tau_ff);
      } else {
        torque_limits.joint_torques(rows(qp.C, torque_limits.rows()), out.x, h_qp(), tau_rows);
        out.servo.tau_ff.setZero();
        const std::vector<int>& joints = torque_limits.joints();
        for (std::size_t i = 0; i < joints.size(); ++i) out.servo.tau_ff[joints[i]] = tau_rows[static_cast<Eigen::Index>(i)];
      }
      if (out.qp_failed) out.servo.tau_ff = tau_good;
      else tau_good = out.servo.tau_ff;
    }
    clock.lap(stages.torque);
    servo.integrate(q, v, out.qdd.tail(model.nj()), out.servo);
    clock.lap(stages.servo);
    ++out.period;
    out.qp_solve_us = microseconds(ts, te);
    out.controller_us = microseconds(t0, Clock::now());
    return out;
  }

  template <class T>
  static T& at(std::vector<T>& list, int i, const char* what) {
    if (i < 0 || i >= static_cast<int>(list.size()))
      invalid(std::string(what) + " index " + std::to_string(i) + " out of range [0, " + std::to_string(list.size()) + ")");
    return list[static_cast<std::size_t>(i)];
  }
};

WholeBodyController::WholeBodyController(const model::Model& model, const ControllerConfig& config)
    : WholeBodyController(model, config, foot_contacts(model)) {}
WholeBodyController::WholeBodyController(const model::Model& model, const ControllerConfig& config,
                                         std::vector<ContactSpec> contacts)
    : impl_(std::make_unique<ControllerImpl>(model, config, std::move(contacts))) {
  impl_->reset(model.nominal_q(), Eigen::VectorXd::Zero(model.nv()));
}
WholeBodyController::WholeBodyController(WholeBodyController&&) noexcept = default;
WholeBodyController::~WholeBodyController() = default;

void WholeBodyController::reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v) {
  impl_->reset(q, v);
}
const StepOutput& WholeBodyController::step(const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Eigen::Ref<const Eigen::VectorXd>& v) {
  return impl_->step(q, v);
}

int WholeBodyController::frame_task_count() const { return static_cast<int>(impl_->frame_tasks.size()); }
const FrameTask& WholeBodyController::frame_task(int i) const { return ControllerImpl::at(impl_->frame_tasks, i, "frame task"); }
void WholeBodyController::set_frame_target(int task, const FrameReference& target) {
  ControllerImpl::at(impl_->frame_tasks, task, "frame task").set_target(target);
}
const ComTask& WholeBodyController::com_task() const { return impl_->com; }
void WholeBodyController::set_com_target(const PointReference& target) { impl_->com.set_target(target); }
const PostureTask& WholeBodyController::posture_task() const { return impl_->posture; }
int WholeBodyController::contact_count() const { return static_cast<int>(impl_->contacts.size()); }
const Contact& WholeBodyController::contact(int k) const { return ControllerImpl::at(impl_->contacts, k, "contact"); }
void WholeBodyController::set_contact_active(int k, bool active) {
  ControllerImpl::at(impl_->contacts, k, "contact").set_active(active);
}
void WholeBodyController::request_refresh() { impl_->force_refresh = true; }
void WholeBodyController::set_stage_timing(bool on) {
  impl_->stage_timing = on;
  impl_->out.stages = StageTimes{};
}
const ContactAcceleration& WholeBodyController::contact_acceleration(int k) const {
  return ControllerImpl::at(impl_->contact_acceleration, k, "contact");
}
void WholeBodyController::set_contact_target(int k, const FrameReference& target) {
  ControllerImpl::at(impl_->contact_acceleration, k, "contact").set_target(target);
}
const FrictionPyramids& WholeBodyController::friction_pyramids(int k) const {
  return ControllerImpl::at(impl_->friction, k, "contact");
}
const ForceRegularization& WholeBodyController::force_regularization() const { return impl_->forces; }
const FloatingBaseDynamics& WholeBodyController::dynamics() const { return impl_->dynamics; }
const MimicCoupling& WholeBodyController::mimic_coupling() const { return impl_->mimic; }
const JointCoordinates& WholeBodyController::coordinates() const { return impl_->coordinates; }
const JointAccelerationLimits& WholeBodyController::joint_limits() const { return impl_->joint_limits; }
const TorqueLimits& WholeBodyController::torque_limits() const { return impl_->torque_limits; }
const ControllerConfig& WholeBodyController::config() const { return impl_->config; }
const Eigen::MatrixXd& WholeBodyController::G() const { return impl_->qp.G; }
const Eigen::VectorXd& WholeBodyController::a() const { return impl_->qp.a; }
const Eigen::MatrixXd& WholeBodyController::C() const { return impl_->qp.C; }
const Eigen::VectorXd& WholeBodyController::l() const { return impl_->qp.l; }
const Eigen::VectorXd& WholeBodyController::u() const { return impl_->qp.u; }
const Eigen::VectorXd& WholeBodyController::xl() const { return impl_->qp.xl; }
const Eigen::VectorXd& WholeBodyController::xu() const { return impl_->qp.xu; }
const qp::Solver& WholeBodyController::solver() const { return impl_->solver; }
const Layout& WholeBodyController::layout() const { return impl_->layout; }
const Eigen::MatrixXd& WholeBodyController::dense_task_rows() const { return impl_->R; }
const Eigen::VectorXd& WholeBodyController::dense_task_targets() const { return impl_->s; }
const Eigen::VectorXd& WholeBodyController::dense_task_weights() const { return impl_->W; }
const Eigen::VectorXd& WholeBodyController::diagonal_task_targets() const { return impl_->s_diag; }
const Eigen::VectorXd& WholeBodyController::diagonal_task_weights() const { return impl_->w_diag; }

}  // namespace frugal::control
