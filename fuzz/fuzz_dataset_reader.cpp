// libFuzzer target: the training-dataset reader (HDF5 layout, shapes, indices,
// finite values). Any input must either load or throw DatasetError.
#include "fuzz/fuzz_input_file.hpp"
#include "io/dataset_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return impulse::fuzzing::read_expecting<impulse::DatasetError>(data, size, ".h5", [](const auto& p) { impulse::read_dataset(p); });
}
