#include "common/histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace alight::common {

int DurationHistogram::bucket_of(uint64_t v) {
  if (v < kSub) return static_cast<int>(v);
  const int msb = 63 - std::countl_zero(v);
  const int shift = msb - kSubBits;
  const int sub = static_cast<int>((v >> shift) & (kSub - 1));
  return std::min(kBuckets - 1, (shift + 1) * kSub + sub);
}

int64_t DurationHistogram::upper_edge(int bucket) {
  if (bucket < kSub) return bucket;
  const int shift = bucket / kSub - 1;
  const int sub = bucket % kSub;
  const uint64_t base = (static_cast<uint64_t>(kSub) | static_cast<uint64_t>(sub)) << shift;
  return static_cast<int64_t>(base + ((uint64_t{1} << shift) - 1));
}

void DurationHistogram::add(int64_t ns) {
  if (ns < 0) ns = 0;
  ++buckets_[bucket_of(static_cast<uint64_t>(ns))];
  if (count_ == 0 || ns < min_) min_ = ns;
  if (count_ == 0 || ns > max_) max_ = ns;
  ++count_;
  sum_ += ns;
}

int64_t DurationHistogram::quantile(double q) const {
  if (count_ == 0) return 0;
  q = std::clamp(q, 0.0, 1.0);
  const auto rank = static_cast<uint64_t>(std::ceil(q * static_cast<double>(count_)));
  uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += buckets_[b];
    if (seen >= std::max<uint64_t>(rank, 1)) return std::clamp(upper_edge(b), min_, max_);
  }
  return max_;
}

}  // namespace alight::common
