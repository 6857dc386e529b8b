#include "neural/message_blocks.hpp"

#include <stdexcept>

namespace impulse {

void MessageBlocks::start_layer(const std::vector<int>& readers, long block_floats) {
  const long blocks = long(readers.size());
  if (storage_.rows() != blocks || storage_.cols() != block_floats) {
    storage_.resize(blocks, block_floats);
    free_.clear();
    for (long k = blocks - 1; k >= 0; --k) free_.push_back(storage_.data() + k * block_floats);
    block_.assign(size_t(blocks), nullptr);
    readers_left_ = std::vector<std::atomic<int>>(size_t(blocks));
    high_water_mark_ = 0;
  }
  if (long(free_.size()) != blocks)
    throw std::logic_error("MessageBlocks: a layer started before the last one gave back all its message blocks");
  for (long k = 0; k < blocks; ++k) readers_left_[size_t(k)].store(readers[size_t(k)], std::memory_order_relaxed);
}

float* MessageBlocks::take(long k) {
  tbb::spin_mutex::scoped_lock lock(free_mutex_);
  float* storage = free_.back();
  free_.pop_back();
  high_water_mark_ = std::max(high_water_mark_, long(block_.size() - free_.size()));
  return block_[size_t(k)] = storage;
}

void MessageBlocks::finished_reading(long k) {
  std::atomic<int>& left = readers_left_[size_t(k)];
  if (left.load(std::memory_order_relaxed) == 0 || left.fetch_sub(1, std::memory_order_acq_rel) == 1)
    give_back(block_[size_t(k)]);
}

void MessageBlocks::give_back(float* storage) {
  tbb::spin_mutex::scoped_lock lock(free_mutex_);
  free_.push_back(storage);
}

}  // namespace impulse
