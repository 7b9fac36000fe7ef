#include <nanobind/nanobind.h>

namespace nb = nanobind;

void expose_swing_trajectory(nb::module_& m) { (void)m; }
