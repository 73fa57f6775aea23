#include <gtest/gtest.h>

#include <random>

#include "common/histogram.hpp"

namespace alight::common {
namespace {

TEST(DurationHistogram, EmptyIsAllZero) {
  DurationHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.quantile(0.5), 0);
  EXPECT_EQ(h.max(), 0);
}

TEST(DurationHistogram, QuantilesWithinBucketResolution) {
  DurationHistogram h;
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int64_t> d(1000, 1000000);
  std::vector<int64_t> v;
  for (int i = 0; i < 20000; ++i) {
    v.push_back(d(rng));
    h.add(v.back());
  }
  std::sort(v.begin(), v.end());
  for (double q : {0.1, 0.5, 0.9, 0.99}) {
    const double exact = static_cast<double>(v[static_cast<size_t>(q * v.size()) - 1]);
    EXPECT_NEAR(static_cast<double>(h.quantile(q)), exact, exact / 16 + 1) << "q=" << q;
  }
  EXPECT_EQ(h.min(), v.front());
  EXPECT_EQ(h.max(), v.back());
  EXPECT_EQ(h.quantile(1.0), v.back());
}

TEST(DurationHistogram, SmallValuesAreExactAndNegativeClampsToZero) {
  DurationHistogram h;
  h.add(-5);
  h.add(3);
  h.add(15);
  EXPECT_EQ(h.min(), 0);
  EXPECT_EQ(h.quantile(0.5), 3);
  EXPECT_EQ(h.quantile(1.0), 15);
}

TEST(DurationHistogram, HugeValuesDoNotOverflowBuckets) {
  DurationHistogram h;
  h.add(std::numeric_limits<int64_t>::max() / 2);
  h.add(1);
  EXPECT_EQ(h.max(), std::numeric_limits<int64_t>::max() / 2);
  EXPECT_EQ(h.quantile(1.0), h.max());
}

}  // namespace
}  // namespace alight::common
