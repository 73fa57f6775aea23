#pragma once

#include <array>
#include <cstdint>

namespace alight::common {

// Distribution of non-negative durations (ns) in fixed memory, so it can be fed from a control
// loop without allocating. Buckets are log-linear: 16 per power of two, so a quantile is within
// 1/16 (6%) of the true value; the exact minimum and maximum are kept aside.
class DurationHistogram {
 public:
  void add(int64_t ns);
  void reset() { *this = DurationHistogram{}; }

  uint64_t count() const { return count_; }
  int64_t min() const { return count_ ? min_ : 0; }
  int64_t max() const { return count_ ? max_ : 0; }
  double mean() const { return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0; }
  // q in [0, 1]; returns the upper edge of the bucket holding the q-quantile, clamped to
  // [min, max]; 0 when empty.
  int64_t quantile(double q) const;

 private:
  static constexpr int kSubBits = 4;
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kBuckets = 64 * kSub;
  static int bucket_of(uint64_t v);
  static int64_t upper_edge(int bucket);

  std::array<uint64_t, kBuckets> buckets_{};
  uint64_t count_ = 0;
  int64_t min_ = 0;
  int64_t max_ = 0;
  int64_t sum_ = 0;
};

}  // namespace alight::common
