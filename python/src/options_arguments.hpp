#pragma once
// The one way the bindings take options: a bound options class is built from keyword arguments
// (`GmPhdOptions(birth_weight=0.1)`), and a function's `options` argument is None, an options
// object or a dict of its fields. Either way a name the class lacks is refused with the same
// ValueError: "<Class>: unknown option 'x' (a, b, c)".
#include <pybind11/pybind11.h>

#include <initializer_list>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>

#include "rigsense/core/errors.hpp"

namespace rigsense::python {

/// The public data attributes of a bound options object (what its constructor takes).
inline std::string option_names(const pybind11::object& self, std::initializer_list<const char*> methods) {
  std::string names;
  for (const pybind11::handle name : pybind11::module_::import("builtins").attr("dir")(self)) {
    const std::string n = pybind11::str(name);
    bool method = n.rfind("_", 0) == 0;
    for (const char* m : methods) method |= n == m;
    if (!method && !pybind11::hasattr(pybind11::getattr(self, name), "__call__"))
      names += (names.empty() ? "" : ", ") + n;
  }
  return names;
}

/// Sets each (name, value) of `values` (kwargs or a dict) on `self`, refusing names that are not
/// its options: private ones, `methods` and anything it lacks.
inline void set_options(pybind11::object self, const pybind11::dict& values,
                        std::initializer_list<const char*> methods = {"check"}) {
  const std::string type_name = pybind11::str(self.get_type().attr("__name__"));
  for (const auto& item : values) {
    const std::string key = pybind11::str(item.first);
    bool known = pybind11::hasattr(self, key.c_str()) && key.rfind("_", 0) != 0;
    for (const char* m : methods) known &= key != m;
    require(known, type_name.c_str(), "unknown option '", key, "' (", option_names(self, methods), ")");
    try {
      self.attr(key.c_str()) = item.second;
    } catch (const pybind11::error_already_set& e) {
      // pybind11's setter says "incompatible function arguments" without naming the field
      if (!e.matches(PyExc_TypeError)) throw;
      const std::string given = pybind11::str(pybind11::type::of(item.second).attr("__name__"));
      const std::string expected = pybind11::str(pybind11::type::of(self.attr(key.c_str())).attr("__name__"));
      require(false, (type_name + "." + key).c_str(), "must be ", expected, ", got ", given, " ",
              std::string(pybind11::repr(item.second)));
    }
  }
}

/// An options object of type T from None (the defaults), a T, or a dict of its fields.
template <typename T>
T options_from(const pybind11::object& object, const char* argument) {
  if (object.is_none()) return T{};
  if (pybind11::isinstance<T>(object)) return object.cast<T>();
  const std::string type_name = pybind11::str(pybind11::type::of<T>().attr("__name__"));
  require(pybind11::isinstance<pybind11::dict>(object), argument, "must be None, a dict or ", type_name);
  pybind11::object options = pybind11::type::of<T>()();
  set_options(options, object.cast<pybind11::dict>());
  return options.cast<T>();
}

/// A bound options class's constructor: `T(field=value, ...)`; T::check() when it has one.
template <typename T, typename = void>
struct has_check : std::false_type {};
template <typename T>
struct has_check<T, std::void_t<decltype(std::declval<const T&>().check())>> : std::true_type {};

template <typename T>
std::unique_ptr<T> options_from_kwargs(const pybind11::kwargs& kwargs) {
  auto options = std::make_unique<T>();
  set_options(pybind11::cast(options.get(), pybind11::return_value_policy::reference), kwargs);
  if constexpr (has_check<T>::value) options->check();
  return options;
}

}  // namespace rigsense::python
