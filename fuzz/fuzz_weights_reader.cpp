// libFuzzer target: the network weights reader (HDF5 layout, shapes, finite
// values). Any input must either load or throw WeightsError.
#include "fuzz/fuzz_input_file.hpp"
#include "io/weights_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return impulse::fuzzing::read_expecting<impulse::WeightsError>(data, size, ".h5", [](const auto& p) { impulse::read_weights(p); });
}
