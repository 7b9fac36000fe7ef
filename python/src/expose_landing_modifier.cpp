#include <nanobind/nanobind.h>

namespace nb = nanobind;

void expose_landing_modifier(nb::module_& m) { (void)m; }
