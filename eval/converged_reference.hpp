#pragma once
// `impulse compare`'s converged reference: the scene integrated by the implicit
// midpoint rule (sim/implicit_midpoint_stepper.hpp) at a sub-step dt/N and
// sampled at the frame times, so that every stepper's error can be measured
// against the motion itself, not only against implicit Euler at the same dt
// (which dissipates: on the default scene it loses 10 % of the angular
// momentum in 0.6 s). N doubles from 2 until halving the sub-step changes the
// sampled positions by less than `change` of the motion (docs/physics.md).
#include <functional>
#include <string>
#include <vector>

#include "scenes/scene_builder.hpp"

namespace impulse {

struct ConvergedReferenceOptions {
  int substeps = 0;          ///< N; 0: chosen by halving, from 2 up to max_substeps
  int max_substeps = 32;
  double change = 0.01;      ///< the halving test's threshold
  double tolerance = 1e-8;   ///< Newton tolerance of each midpoint step
};

struct ConvergedReference {
  int substeps = 0;
  /// max over frames of RMS|x_N - x_2N| / max over frames of RMS|x_2N - x_0|
  /// (NaN when N was given, untested).
  double halving_change = 0.0;
  bool converged = false;       ///< halving_change < change
  std::vector<State> states;    ///< at t_0, t_0 + dt, ..., from the finer run of the test
  std::string failure;          ///< set when a step failed (states end there)
  std::vector<double> rmse_vs_ie;  ///< per frame, RMS|x - x_ie| / diagonal (filled by compare)
};

ConvergedReference converged_reference(const BuiltScene& scene, int steps, const ConvergedReferenceOptions& options,
                                       const std::function<void(const std::string&)>& progress = {});

}  // namespace impulse
