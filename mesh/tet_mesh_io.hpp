#pragma once
// Reading tetrahedral meshes from Gmsh MSH files (2.2 and 4.1) through the Gmsh
// API. Vertices are renumbered densely (in node-tag order) and only nodes used
// by tetrahedra are kept; a mesh whose tets are all negatively oriented is
// reoriented, one with both orientations is an error (an inverted element).
// Gmsh reads in a fresh process (impulse-file-reader, io/guarded_read.hpp),
// so that a file that crashes it is an error, not a crash.
#include <filesystem>
#include <stdexcept>
#include <string>

#include "sim/types.hpp"

namespace impulse {

struct TetMesh {
  Positions vertices;  ///< #V by 3
  TetList tets;        ///< #T by 4, positively oriented
};

struct TriMesh {
  Positions vertices;  ///< #V by 3
  TriList triangles;   ///< #F by 3
};

/// A mesh file that cannot be read; the message names the file.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads the linear tetrahedra (Gmsh element type 4) of an MSH file.
TetMesh read_msh_tet_mesh(const std::filesystem::path& path);

}  // namespace impulse
