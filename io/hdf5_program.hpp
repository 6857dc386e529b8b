#pragma once
// Set-up of the HDF5 library for a program (the `impulse` executable), without
// exposing HDF5's headers: see h5::configure_library() in hdf5_util.hpp.
namespace impulse {
void configure_hdf5_for_program();
}
