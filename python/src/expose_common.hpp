// Python conventions for the plain structs of the bindings (settings, inputs, outputs):
//   .def(keyword_fields())   T(**fields): default-constructed, then each keyword set as its field
//                            (an unknown keyword is a TypeError naming it), plus a readable repr;
//   .def(validated_keyword_fields())  the same, then validate() on the result (ValueError);
//   .def(readable_repr())    only the repr, for outputs that Python does not construct.
// The repr lists every field (the class's properties, in definition order) as
// `GeneratorSettings(control_period=0.005, ...)`; arrays are shown compactly on one line.
// Both work on the fields as bound, so a field added with def_rw/def_ro is covered at once.
#pragma once

#include <string>

#include <nanobind/nanobind.h>

namespace legmotion_python {

namespace nb = nanobind;

/// `TypeName(field=repr, ...)` for any bound object (fields: the properties of its type).
nb::str fields_repr(nb::handle self);

/// Sets each keyword of `kwargs` on `target` (a fresh instance of `type`); TypeError for a
/// keyword that is no field of `type`.
void set_fields(nb::handle type, nb::handle target, const nb::kwargs& kwargs);

struct readable_repr : nb::def_visitor<readable_repr> {
  template <typename Class, typename... Extra>
  void execute(Class& cl, const Extra&...) {
    cl.def("__repr__", [](nb::handle self) { return fields_repr(self); });
  }
};

/// `T(**fields)`: a fresh T, each keyword set as its field, then (Validate) T::validate() on it.
template <bool Validate, typename Class>
void def_keyword_init(Class& cl) {
  using T = typename Class::Type;
  cl.def(
      "__init__",
      [](T* self, const nb::kwargs& kwargs) {
        // Fill a temporary instance through the properties (their setters convert and check
        // the types), then copy it into the instance being initialised.
        nb::object tmp = nb::cast(T{}, nb::rv_policy::move);
        set_fields(nb::type<T>(), tmp, kwargs);
        if constexpr (Validate) nb::cast<const T&>(tmp).validate();
        new (self) T(nb::cast<const T&>(tmp));
      },
      Validate ? "Default values, then each keyword argument set as the field of the same name; "
                 "ValueError naming the field unless the result is valid (validate())."
               : "Default values, then each keyword argument set as the field of the same name.");
  cl.def("__repr__", [](nb::handle self) { return fields_repr(self); });
}

struct keyword_fields : nb::def_visitor<keyword_fields> {
  template <typename Class, typename... Extra>
  void execute(Class& cl, const Extra&...) {
    def_keyword_init<false>(cl);
  }
};

/// keyword_fields, and the instance built is validated: for structs whose validate() needs no
/// other object (GeneratorSettings, Footstep), so that `GeneratorSettings(control_period=1e-6)`
/// is refused where it is written, not when a generator is built from it.
struct validated_keyword_fields : nb::def_visitor<validated_keyword_fields> {
  template <typename Class, typename... Extra>
  void execute(Class& cl, const Extra&...) {
    def_keyword_init<true>(cl);
  }
};

}  // namespace legmotion_python
