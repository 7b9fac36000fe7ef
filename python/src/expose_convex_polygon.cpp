#include <nanobind/nanobind.h>

namespace nb = nanobind;

void expose_convex_polygon(nb::module_& m) { (void)m; }
