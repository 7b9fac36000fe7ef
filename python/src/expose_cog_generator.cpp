#include <nanobind/nanobind.h>

namespace nb = nanobind;

void expose_cog_generator(nb::module_& m) { (void)m; }
