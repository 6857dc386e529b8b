#include "neural/contact_compliance.hpp"

#include <string>

#include "sim/model.hpp"
#include "sim/nonnegative_qp.hpp"
#include "sim/stepper.hpp"

namespace impulse {

ContactCompliance::ContactCompliance(const Model& model, double response_budget_bytes, int max_rounds)
    : hessian_(model), responses_(size_t(model.vertex_count())), masses_(model.masses()),
      response_budget_(response_budget_bytes), max_rounds_(max_rounds) {}

void ContactCompliance::update_pins(const Model& model, const std::vector<char>& pinned) {
  if (factored_ && pinned == factored_pins_) return;
  const std::vector<double>& values = hessian_.assemble(model, pinned);
  cholmod_.analyze(hessian_.pattern());
  if (!cholmod_.factorize(values))
    throw SimulationError("compliant contact: the rest-state Hessian M/dt^2 + H(rest) is not positive definite");
  drop_responses();
  factored_pins_ = pinned;
  factored_ = true;
}

const Eigen::MatrixXd& ContactCompliance::response(int v) {
  if (responses_[size_t(v)].size() > 0) return responses_[size_t(v)];
  const Potential& layout = hessian_.layout();
  const int n = layout.free_dof_count(), dof = layout.free_dof(v);
  const double bytes = 3.0 * n * sizeof(double);
  if (response_bytes_ + bytes > response_budget_) drop_responses();
  response_bytes_ += bytes;
  ++stats_.columns_computed;
  Eigen::MatrixXd& r = responses_[size_t(v)];
  r.resize(n, 3);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n), column;
  for (int k = 0; k < 3; ++k) {
    e[dof + k] = 1.0;
    cholmod_.solve(e, &column);
    r.col(k) = column;
    e[dof + k] = 0.0;
  }
  return r;
}

void ContactCompliance::drop_responses() {
  for (auto& r : responses_) r.resize(0, 0);
  response_bytes_ = 0.0;
  ++drops_;
}

void ContactCompliance::add_entering(const MomentumStepContact& contact, const Positions& x, double t_end,
                                     const std::vector<char>& pinned, std::vector<Contact>* contacts) const {
  std::vector<char> present(size_t(x.rows()), 0);
  for (const Contact& c : *contacts) present[size_t(c.vertex)] = 1;
  for (int v = 0; v < int(x.rows()); ++v) {
    if (pinned[size_t(v)] || present[size_t(v)]) continue;
    const ContactGap g = contact.nearest(x.row(v).transpose(), t_end);
    if (g.distance < contact.thickness()) contacts->push_back({v, g.normal, 0.0});
  }
}

void ContactCompliance::solve_round(const MomentumStepContact& contact, double t_end,
                                    std::vector<Contact>* contacts, Positions* x) {
  const int n = int(contacts->size());
  const Potential& layout = hessian_.layout();
  const double d_hat = contact.thickness(), kappa = contact.stiffness();
  // W = C H0^{-1} C^T from the response columns' 3x3 blocks at the contact vertices.
  Eigen::MatrixXd W(n, n);
  std::vector<const Eigen::MatrixXd*> R(static_cast<size_t>(n), nullptr);
  const double needed = 3.0 * n * layout.free_dof_count() * sizeof(double);
  if (needed > response_budget_)
    throw SimulationError("compliant contact: " + std::to_string(n) + " vertices in contact need " +
                          std::to_string(needed / (1024 * 1024)) + " MB of response columns, over their " +
                          std::to_string(response_budget_ / (1024 * 1024)) + " MB budget (contact_compliance is for bodies resting on few vertices)");
  // A drop while gathering frees the columns already gathered: gather again (then they fit).
  for (int generation = drops_;;) {
    for (int b = 0; b < n; ++b) R[size_t(b)] = &response((*contacts)[size_t(b)].vertex);
    if (generation == drops_) break;
    generation = drops_;
  }
  for (int a = 0; a < n; ++a) {
    const Contact& ca = (*contacts)[size_t(a)];
    const int dof = layout.free_dof(ca.vertex);
    for (int b = 0; b < n; ++b)
      W(a, b) = ca.normal.dot(R[size_t(b)]->middleRows(dof, 3) * (*contacts)[size_t(b)].normal);
  }
  W = 0.5 * (W + W.transpose());  // symmetric up to the solves' rounding
  Eigen::VectorXd previous(n), q(n);
  for (int a = 0; a < n; ++a) {
    const Contact& c = (*contacts)[size_t(a)];
    previous[a] = c.force;
    q[a] = contact.nearest(x->row(c.vertex).transpose(), t_end).distance - d_hat;
  }
  q -= W * previous;
  Eigen::MatrixXd A = W;
  for (int a = 0; a < n; ++a) A(a, a) += 1.0 / (masses_[(*contacts)[size_t(a)].vertex] * kappa);
  const NonnegativeQpResult qp = solve_nonnegative_qp(A, q);
  stats_.qp_iterations += qp.iterations;
  // x += H0^{-1} C^T (f - f_previous), scattered to the free vertices.
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(layout.free_dof_count());
  for (int b = 0; b < n; ++b) {
    Contact& c = (*contacts)[size_t(b)];
    const double change = qp.f[b] - c.force;
    if (change != 0.0) dx += *R[size_t(b)] * (change * c.normal);
    c.force = qp.f[b];
  }
  for (int v = 0; v < int(x->rows()); ++v) {
    const int dof = layout.free_dof(v);
    if (dof >= 0) x->row(v) += dx.segment<3>(dof).transpose();
  }
}

Positions ContactCompliance::correct(const Model& model, const MomentumStepContact& contact, double t_end,
                                     const std::vector<char>& pinned, Positions* x) {
  stats_ = ComplianceStats{};
  update_pins(model, pinned);
  std::vector<Contact> contacts;
  add_entering(contact, *x, t_end, pinned, &contacts);
  for (int round = 0; round < max_rounds_ && !contacts.empty(); ++round) {
    solve_round(contact, t_end, &contacts, x);
    ++stats_.rounds;
    const size_t before = contacts.size();
    add_entering(contact, *x, t_end, pinned, &contacts);
    if (contacts.size() == before) break;
    if (round + 1 == max_rounds_) stats_.unresolved = int(contacts.size() - before);
  }
  stats_.contacts = int(contacts.size());
  Positions target_shift = Positions::Zero(x->rows(), 3);
  const double dt = model.dt();
  for (const Contact& c : contacts)
    target_shift.row(c.vertex) = (dt * dt * c.force / masses_[c.vertex]) * c.normal.transpose();
  return target_shift;
}

}  // namespace impulse
