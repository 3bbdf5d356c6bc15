#include "speaku2/core/animation.hpp"

#include <algorithm>

namespace speaku2::core {

double Track::valueAt(double frame) const {
  if (keys.empty()) return 0.0;
  if (frame <= keys.front().frame) return keys.front().value;
  if (frame >= keys.back().frame) return keys.back().value;
  const auto it = std::upper_bound(keys.begin(), keys.end(), frame,
                                   [](double f, const Key& k) { return f < k.frame; });
  const Key& hi = *it;
  const Key& lo = *(it - 1);
  const double span = hi.frame - lo.frame;
  if (span <= 0.0) return hi.value;
  return lo.value + (hi.value - lo.value) * (frame - lo.frame) / span;
}

}  // namespace speaku2::core

namespace speaku2::core {

std::size_t Animation::keyCount() const {
  std::size_t n = 0;
  for (const auto& t : tracks) n += t.keys.size();
  return n;
}

}  // namespace speaku2::core
