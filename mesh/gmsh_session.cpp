#include "mesh/gmsh_session.hpp"

#include <gmsh.h>

namespace impulse {
namespace {
std::mutex& gmsh_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

GmshSession::GmshSession() : lock_(gmsh_mutex()) {
  gmsh::initialize(0, nullptr, /*readConfigFiles=*/false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.Verbosity", 0);
}

GmshSession::~GmshSession() { gmsh::finalize(); }

}  // namespace impulse
