#include <nanobind/nanobind.h>

namespace nb = nanobind;

void expose_leg_qp(nb::module_& m) { (void)m; }
