#include "neural/neural_stepper.hpp"

#include <sstream>

#include "neural/contact_compliance.hpp"
#include "neural/contact_impulse_spread.hpp"
#include "neural/velocity_projection.hpp"
#include "sim/contact_system.hpp"
#include "sim/momentum_step.hpp"
#include "sim/model.hpp"
#include "sim/phase_clock.hpp"
#include "sim/warnings.hpp"

namespace impulse {
namespace {

std::string describe_outside(const std::string& name, double lo, double hi, const TrainedRange& r,
                             const char* unit) {
  std::ostringstream os;
  os << name << ": the scene spans [" << lo << ", " << hi << "] " << unit
     << ", outside the trained range [" << r.lo << ", " << r.hi << "] " << unit << " (by ";
  if (lo < r.lo) os << r.lo - lo << " " << unit << " below";
  if (lo < r.lo && hi > r.hi) os << " and ";
  if (hi > r.hi) os << hi - r.hi << " " << unit << " above";
  os << ")";
  return os.str();
}

}  // namespace

std::string contact_compliance_conflict(const NeuralOptions& o) {
  if (!o.contact_compliance || o.contact_iterations == 1) return "";
  return "runs one network pass: contact_iterations must be 1, not " + std::to_string(o.contact_iterations);
}

NeuralStepper::NeuralStepper(std::shared_ptr<const NetworkWeights> weights, NeuralOptions options)
    : weights_(std::move(weights)), options_(options) {
  validate_layout(*weights_);
  if (options_.bf16) weights_ = std::make_shared<const NetworkWeights>(with_bf16_products(*weights_));
  if (const std::string conflict = contact_compliance_conflict(options_); !conflict.empty())
    throw std::invalid_argument("contact_compliance " + conflict);
}

NeuralStepper::~NeuralStepper() = default;

std::vector<std::string> NeuralStepper::check_model(const Model& model) const {
  return check_model(model, build_mesh_graph(model));
}

std::vector<std::string> NeuralStepper::check_model(const Model& model, const MeshGraph& g) const {
  const NetworkWeights& w = *weights_;
  const BodyKind kind = w.body == NetworkBody::Solid ? BodyKind::Solid : BodyKind::Shell;
  for (const Body& b : model.bodies())
    if (b.kind != kind)
      throw std::invalid_argument("body '" + b.name + "' is a " +
                                  (b.kind == BodyKind::Solid ? "solid" : "shell") + " but the " +
                                  to_string(w.kind) + " weights are for " + to_string(w.body) + "s");
  std::vector<std::pair<std::string, std::pair<double, double>>> spans;
  const auto [lmin, lmax] = std::minmax_element(g.rest_length.begin(), g.rest_length.end());
  spans.push_back({"edge_length", {*lmin, *lmax}});
  auto span_of = [&](auto get) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Body& b : model.bodies()) {
      lo = std::min(lo, get(b));
      hi = std::max(hi, get(b));
    }
    return std::make_pair(lo, hi);
  };
  const bool shell = kind == BodyKind::Shell;
  spans.push_back({"youngs_modulus", span_of([&](const Body& b) { return shell ? b.shell.youngs_modulus : b.solid.youngs_modulus; })});
  spans.push_back({"poisson_ratio", span_of([&](const Body& b) { return shell ? b.shell.poisson_ratio : b.solid.poisson_ratio; })});
  spans.push_back({"density", span_of([&](const Body& b) { return shell ? b.shell.density : b.solid.density; })});
  if (shell) spans.push_back({"thickness", span_of([](const Body& b) { return b.shell.thickness; })});
  spans.push_back({"dt", {model.dt(), model.dt()}});
  const std::map<std::string, const char*> units{{"edge_length", "m"}, {"youngs_modulus", "Pa"},
                                                 {"poisson_ratio", ""}, {"density", "kg/m^3"},
                                                 {"thickness", "m"}, {"dt", "s"}};
  std::vector<std::string> problems;
  for (const auto& [name, span] : spans) {
    const auto it = w.ranges.find(name);
    if (it == w.ranges.end()) continue;
    if (!it->second.contains(span.first) || !it->second.contains(span.second))
      problems.push_back(describe_outside(name, span.first, span.second, it->second, units.at(name)));
  }
  if (!problems.empty() && !options_.allow_out_of_range) {
    std::string msg = "the scene is outside what the " + to_string(w.kind) + " weights were trained on:";
    for (const auto& p : problems) msg += "\n  " + p;
    msg += "\n(set the stepper option allow_out_of_range to run anyway)";
    throw std::invalid_argument(msg);
  }
  return problems;
}

void NeuralStepper::refine(const Model& model, const State& state, Positions* x, StepStats* stats) {
  if (!refiner_) refiner_ = std::make_unique<QuasiNewtonStepper>();
  StepStats r;
  refiner_->refine(model, state, options_.refine_iterations, x, &r);
  stats->residual = r.residual;
  stats->assembly_ms += r.assembly_ms;
  stats->factorization_ms += r.factorization_ms;
  stats->analysis_ms += r.analysis_ms;
  stats->solve_ms += r.solve_ms;
  stats->line_search_ms += r.line_search_ms;
  stats->newton_trace = std::move(r.newton_trace);
}

void NeuralStepper::order_step_inputs(const State& start, const std::vector<char>& pinned) {
  PhaseClock clock(&times_->features_ms);  // the renumbering is input preparation
  order_.to_network(start.x, &start_in_network_order_.x);
  order_.to_network(start.v, &start_in_network_order_.v);
  start_in_network_order_.t = start.t;
  pinned_in_network_order_ = order_.to_network(pinned);
}

void NeuralStepper::predict_and_search(const Model& model, const Positions& x_m, Positions* x) {
  skipped_network_ = false;
  {
    PhaseClock clock(&times_->features_ms);
    order_.to_network(*x, &x_in_network_order_);
  }
  predict(model, start_in_network_order_, pinned_in_network_order_, &x_in_network_order_);
  if (skipped_network_) return;  // *x is x_m, as predict() left it
  {
    PhaseClock clock(&times_->impulse_ms);
    order_.to_model(x_in_network_order_, x);
  }
  ++network_passes_;
  if (!line_search_) return;
  PhaseClock clock(&times_->line_search_ms);
  line_search_->search(x_m, x);
}

void NeuralStepper::do_prepare(const Model& model) {
  if (bound_ == model.id()) return;
  bound_ = 0;  // until this model is bound: a refused one leaves no half-bound state
  order_ = VertexOrder::bandwidth_reducing(model);
  graph_ = build_mesh_graph(model, order_);
  for (const auto& warning : check_model(model, graph_)) report_warning(name(), warning);
  order_.to_network(model.masses(), &masses_);
  order_.to_network(model.rest_positions(), &rest_);
  contact_ = model.contact() ? model.contact()->make_momentum_step_contact(model) : nullptr;
  spread_ = contact_ && options_.contact_spread_rings > 0  // in the model's order, as the contact it spreads
                ? std::make_unique<ContactImpulseSpread>(build_mesh_graph(model), model.masses(),
                                                         options_.contact_spread_rings)
                : nullptr;
  compliance_ = contact_ && options_.contact_compliance ? std::make_unique<ContactCompliance>(model) : nullptr;
  line_search_ = options_.line_search ? std::make_unique<NetworkLineSearch>(model) : nullptr;
  bind(model);
  bound_ = model.id();
}

void NeuralStepper::separate_in_passes(const Model& model, const State& state, const std::vector<char>& pinned,
                                      Positions* x_m, Positions* x) {
  const double t_end = state.t + model.dt();
  for (int pass = 1;; ++pass) {
    Positions displacement;
    {
      PhaseClock clock(&times_->contact_ms);
      const Positions predicted = *x;
      contact_->separate(state, t_end, pinned, x);
      displacement = *x - predicted;
    }
    if (pass >= options_.contact_iterations || displacement.cwiseAbs().maxCoeff() == 0.0) {
      *x_m += displacement;
      return;
    }
    *x_m += spread_ ? spread_->spread(displacement, pinned) : displacement;
    *x = *x_m;
    predict_and_search(model, *x_m, x);
  }
}

void NeuralStepper::do_step(const Model& model, const State& state, State* next, StepStats* stats) {
  do_prepare(model);
  NeuralPhaseTimes& t = stats->neural;
  t.layer_ms.assign(weights_->layer_count(), 0.0);  // predict() adds each pass's layer times
  times_ = &t;
  network_passes_ = 0;
  const double dt = model.dt(), t_end = state.t + dt;
  const std::vector<char> pinned = model.pinned_mask(t_end);
  // 1. Momentum step with pins and contact (its contact displacement spread
  //    over the contact vertices' rings with contact_spread_rings).
  Positions x_m;
  {
    PhaseClock clock(&t.momentum_step_ms);
    next->x = momentum_step(model, state, contact_.get());
    if (spread_) {
      const Positions x_free = momentum_step(model, state, nullptr);
      next->x = x_free + spread_->spread(next->x - x_free, pinned);
    }
    x_m = next->x;
  }
  // 2. Network, and 2a. its line search.
  order_step_inputs(state, pinned);
  predict_and_search(model, x_m, &next->x);
  // 2b. Contact again on the network's output; its displacement is a contact
  //     impulse, so it joins the momentum step's for the projection's targets.
  //     With contact_iterations > 1 the network runs again from the momentum
  //     step plus that displacement (spread, with contact_spread_rings), until
  //     no vertex needs separating; the last pass's stays per vertex. With
  //     contact_compliance the compliant solve replaces the passes, and its
  //     contact impulse joins x_m the same way.
  if (contact_ && options_.contact_after_network) {
    if (compliance_) {
      PhaseClock clock(&t.contact_ms);
      x_m += compliance_->correct(model, *contact_, t_end, pinned, &next->x);
      if (compliance_->last_stats().unresolved > 0) {  // still entering after the last round
        const Positions corrected = next->x;
        contact_->separate(state, t_end, pinned, &next->x);
        x_m += next->x - corrected;
      }
    } else {
      separate_in_passes(model, state, pinned, &x_m, &next->x);
    }
  }
  // 2c. Refinement: ie-qn iterations on the full eq. 9 potential.
  if (options_.refine_iterations > 0) {
    PhaseClock clock(&t.refine_ms);
    refine(model, state, &next->x, stats);
  }
  // 3. Velocities.
  PhaseClock clock(&t.projection_ms);
  next->v = (next->x - state.x) / dt;
  next->t = t_end;
  // Where the step left x_m as it is (a skipped network, or one whose impulses
  // all vanished), v = (x_m - x_n) / dt has the target momenta by their own
  // definition (step_momentum of x_m); the projection would only move rounding.
  if (options_.velocity_projection && next->x != x_m) {
    for (size_t b = 0; b < model.bodies().size(); ++b) {
      if (model.body_is_pinned(int(b), t_end)) continue;
      const Body& body = model.bodies()[b];
      const int begin = body.first_vertex, end = begin + body.vertex_count;
      const MomentumTarget target = step_momentum(model.masses(), state.x, x_m, dt, begin, end);
      project_velocities(model.masses(), next->x, begin, end, target, &next->v);
    }
  }
  stats->iterations = network_passes_ * weights_->layer_count();
}

}  // namespace impulse
