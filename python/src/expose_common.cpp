#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include "expose_common.hpp"
#include "legmotion/common.hpp"

namespace nb = nanobind;
using namespace legmotion;

namespace legmotion_python {

namespace {
std::string one_line(const std::string& text) {
  std::string out;
  bool space = false;
  for (char c : text) {
    if (c == ' ' || c == '\n' || c == '\t' || c == '\r') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

bool is_field(nb::handle type, nb::handle name) {
  const std::string n = nb::cast<std::string>(name);
  if (n.empty() || n[0] == '_') return false;
  for (nb::handle klass : nb::borrow<nb::tuple>(type.attr("__mro__"))) {
    nb::object dict = klass.attr("__dict__");
    if (dict.attr("__contains__")(name).equal(nb::bool_(true))) {
      nb::object builtins = nb::module_::import_("builtins");
      return nb::isinstance(dict[name], builtins.attr("property"));
    }
  }
  return false;
}
}  // namespace

nb::str fields_repr(nb::handle self) {
  nb::handle type = self.type();
  nb::object enum_type = nb::module_::import_("enum").attr("Enum");
  std::string out = nb::cast<std::string>(type.attr("__name__")) + "(";
  bool first = true;
  nb::object items = type.attr("__dict__").attr("items")();
  for (nb::handle item : items) {
    nb::handle name = nb::borrow<nb::tuple>(item)[0];
    if (!is_field(type, name)) continue;
    nb::object value = nb::getattr(self, name);
    std::string text;
    if (nb::hasattr(value, "shape") && nb::hasattr(value, "dtype")) {
      nb::object np = nb::module_::import_("numpy");
      nb::dict kw;
      kw["precision"] = 6;
      kw["separator"] = ", ";
      kw["threshold"] = 16;
      kw["max_line_width"] = 1000000;
      text = nb::cast<std::string>(np.attr("array2string")(value, **kw));
    } else if (nb::isinstance(value, enum_type)) {  // Side.Left, not <Side.Left: 0>
      text = nb::cast<std::string>(value.type().attr("__name__")) + "." +
             nb::cast<std::string>(value.attr("name"));
    } else {
      text = nb::cast<std::string>(nb::repr(value));
    }
    out += (first ? "" : ", ") + nb::cast<std::string>(name) + "=" + one_line(text);
    first = false;
  }
  return nb::str((out + ")").c_str());
}

void set_fields(nb::handle type, nb::handle target, const nb::kwargs& kwargs) {
  const std::string type_name = nb::cast<std::string>(type.attr("__name__"));
  for (auto [name, value] : kwargs) {
    const std::string field = nb::cast<std::string>(name);
    if (!is_field(type, name))
      throw nb::type_error((type_name + "() got an unexpected keyword '" + field + "' (not a field)").c_str());
    nb::object current = nb::getattr(target, name);
    nb::object given = nb::borrow(value);
    // An array field (Eigen) takes any sequence numpy reads as one of its shape: center=[0, 0, 0.1].
    const bool array = nb::hasattr(current, "shape") && nb::hasattr(current, "dtype");
    if (array && !nb::hasattr(value, "shape")) {
      try {
        given = nb::module_::import_("numpy").attr("asarray")(value, current.attr("dtype"));
      } catch (const nb::python_error&) {
        given = nb::borrow(value);
      }
    }
    try {
      nb::setattr(target, name, given);
    } catch (const nb::python_error& e) {
      if (!e.matches(PyExc_TypeError)) throw;
      // One line naming the keyword and what it takes, not nanobind's list of overloads.
      std::string expected = nb::cast<std::string>(current.type().attr("__name__"));
      if (array) expected += " of shape " + nb::cast<std::string>(nb::repr(current.attr("shape")));
      std::string got = nb::cast<std::string>(nb::repr(value));
      if (got.size() > 60) got = got.substr(0, 57) + "...";
      throw nb::type_error((type_name + "(): " + field + " must be " + expected + ", got " + got).c_str());
    }
  }
}

}  // namespace legmotion_python

using legmotion_python::keyword_fields;
using legmotion_python::readable_repr;

void expose_common(nb::module_& m) {
  nb::enum_<Side>(m, "Side")
      .value("Left", Side::Left)
      .value("Right", Side::Right);
  m.def("other", &other, "The other leg.");

  nb::class_<Pose2>(m, "Pose2", "A pose on the ground: x, y [m], yaw [rad], world frame.")
      .def("__init__", [](Pose2* p, double x, double y, double yaw) { new (p) Pose2{x, y, yaw}; },
           nb::arg("x") = 0.0, nb::arg("y") = 0.0, nb::arg("yaw") = 0.0)
      .def_rw("x", &Pose2::x)
      .def_rw("y", &Pose2::y)
      .def_rw("yaw", &Pose2::yaw)
      .def(readable_repr());

  // InvalidArgument reaches Python as ValueError; its message starts with the field name.
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}
