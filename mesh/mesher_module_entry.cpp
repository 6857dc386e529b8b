// The mesher module's entry point (mesh/mesher_module.hpp): the table of
// mesh/meshing.hpp's functions, compiled into impulse_mesher.so.
#include "mesh/meshing.hpp"
#include "mesh/mesher_module.hpp"

namespace {

const impulse::MesherApi kApi{
    impulse::kMesherApiVersion,
    int(sizeof(impulse::MesherApi)),
    &impulse::meshing::generate_tet_primitive,
    &impulse::meshing::generate_surface_primitive,
    &impulse::meshing::tetrahedralize_surface,
    &impulse::meshing::read_surface_mesh,
};

}  // namespace

extern "C" __attribute__((visibility("default"))) const impulse::MesherApi* impulse_mesher_api() { return &kApi; }
