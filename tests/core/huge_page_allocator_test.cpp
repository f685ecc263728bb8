#include "spherelet/core/huge_page_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace spherelet {
namespace {

TEST(HugePageAllocator, LargeBlocksAreHugePageAligned) {
  FlatVector<double> big(1 << 20);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(big.data()) % HugePageAllocator<double>::kHugePage, 0u);
  big.back() = 1;
  EXPECT_EQ(big.back(), 1);
}

TEST(HugePageAllocator, SmallBlocksAndGrowthWork) {
  FlatVector<int> v;
  for (int i = 0; i < 1'000'000; ++i) v.push_back(i);  // crosses the huge-page threshold
  for (int i = 0; i < 1'000'000; i += 9973) EXPECT_EQ(v[i], i);
}

TEST(HugePageAllocator, ExplicitValuesAreStillInitialised) {
  FlatVector<double> v(5000, 3.5);
  for (double x : v) EXPECT_EQ(x, 3.5);
}

}  // namespace
}  // namespace spherelet
