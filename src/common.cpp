#include "legmotion/common.hpp"

#include <cmath>

namespace legmotion {

double wrap_angle(double a) {
  const double two_pi = 2.0 * M_PI;
  a = std::fmod(a + M_PI, two_pi);
  if (a < 0.0) a += two_pi;
  return a - M_PI;
}

}  // namespace legmotion
