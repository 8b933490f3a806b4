#include "ballast/sim/mechanisms/mechanism.h"

#include <cmath>
#include <sstream>

namespace ballast::sim {

bool ParamSpec::admits(double v) const {
  if (!std::isfinite(v)) return false;
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string ParamSpec::range_text() const {
  std::ostringstream o;
  o.precision(6);
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (lo && hi)
    o << "from " << min << (min_open ? " (exclusive)" : "") << " to " << max << (max_open ? " (exclusive)" : "");
  else if (lo)
    o << (min_open ? "above " : "at least ") << min;
  else if (hi)
    o << (max_open ? "below " : "at most ") << max;
  else
    o << "any finite number";
  return o.str();
}

}  // namespace ballast::sim
