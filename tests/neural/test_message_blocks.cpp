// The pool of message blocks (neural/message_blocks.hpp): a block goes back
// to the pool when its last reader has finished, not before; the block freed
// last is handed out first (so that it is still in cache); and a layer cannot
// start while a block of the last one is still out.
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

#include "neural/message_blocks.hpp"

namespace impulse::testing {
namespace {

TEST(MessageBlocks, GivesABlockBackAfterItsLastReaderAndHandsOutTheLastFreedFirst) {
  MessageBlocks pool;
  const std::vector<int> readers = {2, 1, 0, 3};
  pool.start_layer(readers, 16);
  float* b0 = pool.take(0);
  float* b1 = pool.take(1);
  EXPECT_NE(b0, b1);
  EXPECT_EQ(pool.block(0), b0);
  pool.finished_reading(0);  // one of block 0's two readers
  pool.finished_reading(1);  // block 1's only reader: back in the pool
  float* b2 = pool.take(2);
  EXPECT_EQ(b2, b1) << "the block freed last comes out first";
  pool.finished_reading(2);  // block 2 has no reader: its writer gives it back
  float* b3 = pool.take(3);
  EXPECT_EQ(b3, b1);
  EXPECT_NE(b3, b0) << "block 0 still has a reader to come";
  EXPECT_EQ(pool.high_water_mark(), 2);
  EXPECT_THROW(pool.start_layer(readers, 16), std::logic_error) << "blocks 0 and 3 are still out";
  pool.finished_reading(0);
  for (int i = 0; i < 3; ++i) pool.finished_reading(3);
  pool.start_layer(readers, 16);
  std::set<float*> distinct;
  for (long k = 0; k < 4; ++k) distinct.insert(pool.take(k));
  EXPECT_EQ(distinct.size(), 4u) << "every block its own storage when all are out at once";
  EXPECT_EQ(pool.high_water_mark(), 4);
}

}  // namespace
}  // namespace impulse::testing
