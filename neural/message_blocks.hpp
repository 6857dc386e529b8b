#pragma once
// Where a layer's messages m_ij live between their edge block and the node
// blocks that sum them (neural/graph_network.hpp): one kRowBlock-row block of
// storage per edge block, taken from a pool when the edge block runs and
// given back once the last node block that reads it has summed its rows.
//
// Why a pool: a message is read only by its receiver's node block, which in
// the network's bandwidth order runs a few MB behind the edge front. Writing
// the messages into one 2E x H matrix made every row travel to memory and
// back (2E x H x 4 bytes per layer, 78 MB at the paper's size on the
// Armadillo) although each was read while still in cache. Blocks taken most
// recently freed first are still in cache when they are written again, so
// only the pool's high-water mark (the blocks alive at once) is ever touched.
// Which block holds a message does not change its value: results are bitwise
// those of the one matrix.
#include <atomic>
#include <vector>

#include <tbb/spin_mutex.h>

#include "neural/mlp.hpp"

namespace impulse {

class MessageBlocks {
 public:
  /// Before a layer: `readers[k]` node blocks will read edge block k's
  /// messages, each block holds block_floats floats. Allocates only when
  /// the number of blocks or their size grows.
  void start_layer(const std::vector<int>& readers, long block_floats);
  /// Edge block k's storage, taken from the pool (the block freed last first).
  float* take(long k);
  /// Edge block k's messages (after take(k) returned, before its last reader finished).
  const float* block(long k) const { return block_[size_t(k)]; }
  /// One of edge block k's readers has summed its rows; the last one gives
  /// the block back to the pool. An edge block without readers is given back
  /// by its writer, through the same call.
  void finished_reading(long k);
  /// The most blocks alive at once since the pool was made (a diagnostic).
  long high_water_mark() const { return high_water_mark_; }

 private:
  void give_back(float* storage);

  MatrixF storage_;                 // blocks x block_floats
  std::vector<float*> free_;        // last in, first out
  std::vector<float*> block_;       // per edge block: its storage this layer
  std::vector<std::atomic<int>> readers_left_;
  tbb::spin_mutex free_mutex_;
  long high_water_mark_ = 0;
};

}  // namespace impulse
