#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace alight::common {

// The upper median of values (the element at size / 2 once sorted); values must not be empty.
// Taken by value: the caller moves in a vector it no longer needs, or pays for a copy.
template <class T>
T median(std::vector<T> values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace alight::common
