// Gmsh reading an MSH file for the mesh reader program (mesh/meshing.hpp).
#include <gmsh.h>

#include <stdexcept>

#include "mesh/gmsh_session.hpp"
#include "mesh/meshing.hpp"
#include "mesh/packed_arrays.hpp"

namespace impulse::meshing {

std::string read_msh_packed_in_process(const std::string& name) {
  GmshSession session;
  std::vector<std::size_t> node_tags, tet_tags, tet_nodes;
  std::vector<double> coords, params;
  try {
    gmsh::open(name);
    gmsh::model::mesh::getNodes(node_tags, coords, params, -1, -1, false, false);
    gmsh::model::mesh::getElementsByType(4, tet_tags, tet_nodes);
  } catch (...) {
    // Gmsh's exceptions carry no text; its logger holds the reason.
    std::string reason;
    gmsh::logger::getLastError(reason);
    throw std::runtime_error("Gmsh could not read the mesh" + (reason.empty() ? "" : " (" + reason + ")"));
  }
  std::string out;
  pack(node_tags, &out);
  pack(coords, &out);
  pack(tet_tags, &out);
  pack(tet_nodes, &out);
  return out;
}

}  // namespace impulse::meshing
