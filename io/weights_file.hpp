#pragma once
// Weights files (HDF5, docs/file-formats.md): one self-describing file per
// trained network. The reader checks the format, the model kind, body, sizes
// and feature lists, and rejects a mismatch with a message that says what differs.
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "neural/network_weights.hpp"

namespace impulse {

class WeightsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

void write_weights(const std::filesystem::path& path, const NetworkWeights& w);
/// Reads and validates. If `expected_kind` is given, a file of another kind is
/// rejected naming both.
NetworkWeights read_weights(const std::filesystem::path& path,
                            std::optional<NetworkKind> expected_kind = std::nullopt);
/// The same read in this process, unguarded (io/guarded_read.hpp): for the
/// file reader program.
NetworkWeights read_weights_in_process(const std::filesystem::path& path,
                                       std::optional<NetworkKind> expected_kind = std::nullopt);

}  // namespace impulse
