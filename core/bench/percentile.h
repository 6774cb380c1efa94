// The percentiles the timeX benchmarks print: the sample nearest to rank
// p (n - 1), so that p = 0.5 is the median of an odd count and 0 and 1 are the
// least and the greatest.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace cplslam::bench {

inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

}  // namespace cplslam::bench
