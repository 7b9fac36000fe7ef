#include <nanobind/nanobind.h>

namespace nb = nanobind;

void expose_pattern_generator(nb::module_& m) { (void)m; }
