#include <stdexcept>

#include "io/install_layout.hpp"
#include "io/module_loader.hpp"
#include "sim/nlp_solver.hpp"

namespace impulse {
namespace {

ModuleSlot<NlpSolverApi>& slot() {
  static ModuleSlot<NlpSolverApi> s;
  return s;
}

}  // namespace

const NlpSolverApi& nlp_solver_module() {
  return slot().get([]() -> const NlpSolverApi& {
    return load_checked_module<NlpSolverApi, std::runtime_error>(
        nlp_solver_module_file(), nlp_solver_module_search_note(),
        {"impulse's NLP solver (Ipopt)", kNlpSolverEntryPoint, kNlpSolverApiVersion, "IMPULSE_NLP_SOLVER"});
  });
}

bool nlp_solver_module_loaded() { return slot().loaded(); }

}  // namespace impulse
