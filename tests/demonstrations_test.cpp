// DemoIndex: each row's demonstration slot and the newest row of its demonstration below a
// visible size, against a brute-force reference.
#include "ilogmr/demonstrations.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace {

TEST(DemoIndex, NewestRowBelowEachVisibleSizeMatchesBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> pick(0, 5);
  const std::int64_t ids[] = {42, -3, 7, 1000000000000LL, 0, 9};
  std::vector<std::int64_t> id_of;
  ilogmr::DemoIndex index(1000);
  for (std::size_t r = 0; r < 300; ++r) {  // demonstrations interleaved at random
    id_of.push_back(ids[pick(rng)]);
    index.append(r, id_of.back());
  }
  for (std::size_t visible = 1; visible <= id_of.size(); visible += 7)
    for (std::size_t r = 0; r < visible; ++r) {
      std::size_t want = r;
      for (std::size_t k = r; k < visible; ++k)
        if (id_of[k] == id_of[r]) want = k;
      ASSERT_EQ(index.last_row(r, visible), want) << "row " << r << ", visible " << visible;
      ASSERT_EQ(index.slot(r) == index.slot(0), id_of[r] == id_of[0]);
    }
}

TEST(DemoIndex, ManyDemonstrationsAcrossChunks) {
  const std::size_t n = 10000;  // more slots and rows than one 4096-entry chunk
  ilogmr::DemoIndex index(n);
  for (std::size_t r = 0; r < n; ++r) index.append(r, static_cast<std::int64_t>(r / 2));
  for (std::size_t r = 0; r < n; r += 97) {
    EXPECT_EQ(index.last_row(r, n), r | 1u);
    EXPECT_EQ(index.last_row(r & ~std::size_t{1}, (r & ~std::size_t{1}) + 1), r & ~std::size_t{1});
    EXPECT_EQ(index.slot(r), static_cast<std::uint32_t>(r / 2));
  }
}

}  // namespace
