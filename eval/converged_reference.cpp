#include "eval/converged_reference.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "sim/diagnostics.hpp"
#include "sim/implicit_midpoint_stepper.hpp"

namespace impulse {
namespace {

/// The scene at dt/N for steps*N midpoint steps, sampled every N-th.
std::vector<State> midpoint_rollout(const BuiltScene& scene, int steps, int n, double tolerance, std::string* failure) {
  SceneSpec spec = scene.spec;
  spec.dt = scene.spec.dt / n;
  const BuiltScene fine = build_scene(spec);
  NewtonOptions o;
  o.tolerance = tolerance;
  o.max_iterations = 200;
  ImplicitMidpointStepper stepper(o);
  std::vector<State> frames{scene.initial};
  State s = scene.initial, next;
  for (int k = 1; k <= steps; ++k) {
    for (int j = 0; j < n; ++j) {
      try {
        stepper.step(fine.model, s, &next);
      } catch (const std::exception& e) {
        *failure = "midpoint step " + std::to_string((k - 1) * n + j + 1) + " at dt/" + std::to_string(n) + ": " + e.what();
        return frames;
      }
      std::swap(s, next);
    }
    frames.push_back(s);
  }
  return frames;
}

}  // namespace

ConvergedReference converged_reference(const BuiltScene& scene, int steps, const ConvergedReferenceOptions& options,
                                       const std::function<void(const std::string&)>& progress) {
  ConvergedReference r;
  auto run = [&](int n) {
    if (progress) progress("converged reference (implicit midpoint, dt/" + std::to_string(n) + ")");
    return midpoint_rollout(scene, steps, n, options.tolerance, &r.failure);
  };
  if (options.substeps > 0) {
    r.substeps = options.substeps;
    r.states = run(r.substeps);
    r.halving_change = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  int n = 2;
  std::vector<State> coarse = run(n);
  for (;;) {
    std::vector<State> fine = run(2 * n);
    if (!r.failure.empty()) {
      r.substeps = 2 * n;
      r.states = std::move(fine);
      return r;
    }
    double change = 0.0, motion = 0.0;
    for (size_t k = 0; k < fine.size() && k < coarse.size(); ++k) {
      change = std::max(change, position_rms(coarse[k].x, fine[k].x));
      motion = std::max(motion, position_rms(fine[k].x, fine[0].x));
    }
    r.substeps = 2 * n;
    r.halving_change = motion > 0 ? change / motion : 0.0;
    r.converged = r.halving_change < options.change;
    r.states = std::move(fine);
    if (r.converged || 4 * n > options.max_substeps) return r;
    coarse = std::move(r.states);
    n *= 2;
  }
}

}  // namespace impulse
