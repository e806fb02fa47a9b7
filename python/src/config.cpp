// The configuration from Python: a case is TOML text, parsed by the library's own parse_config,
// so that a case built from a dict has the command line's schema, defaults and messages.
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <toml++/toml.h>

#include "bindings.hpp"
#include "ripples/config/config.hpp"

namespace py = pybind11;

namespace ripples::python {

namespace {

toml::table table_of(const py::dict& d, const std::string& where);

toml::array array_of(const py::handle& seq, const std::string& where) {
  toml::array a;
  std::size_t i = 0;
  for (const py::handle item : seq) {
    const std::string w = fmt::format("{}[{}]", where, i++);
    if (py::isinstance<py::dict>(item))
      a.push_back(table_of(py::reinterpret_borrow<py::dict>(item), w));
    else if (py::isinstance<py::list>(item) || py::isinstance<py::tuple>(item))
      a.push_back(array_of(item, w));
    else if (py::isinstance<py::bool_>(item))
      a.push_back(item.cast<bool>());
    else if (py::hasattr(item, "__index__"))
      a.push_back(item.cast<std::int64_t>());
    else if (py::isinstance<py::float_>(item) || py::hasattr(item, "__float__"))
      a.push_back(item.cast<double>());
    else if (py::isinstance<py::str>(item))
      a.push_back(item.cast<std::string>());
    else
      throw ConfigError(fmt::format("{}: a value of type {} has no TOML form (use numbers, booleans, strings, lists "
                                    "and dicts)", w, py::str(py::type::handle_of(item).attr("__name__")).cast<std::string>()));
  }
  return a;
}

toml::table table_of(const py::dict& d, const std::string& where) {
  toml::table t;
  for (const auto& [k, v] : d) {
    if (!py::isinstance<py::str>(k))
      throw ConfigError(fmt::format("{}: the keys of a case are strings, not {}", where.empty() ? "the case" : where,
                                    py::repr(k).cast<std::string>()));
    const std::string key = k.cast<std::string>();
    const std::string w = where.empty() ? key : where + "." + key;
    if (v.is_none())
      throw ConfigError(fmt::format("{}: None has no TOML form (leave the key out for its default)", w));
    if (py::isinstance<py::dict>(v))
      t.insert_or_assign(key, table_of(py::reinterpret_borrow<py::dict>(v), w));
    else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v))
      t.insert_or_assign(key, array_of(v, w));
    else if (py::isinstance<py::bool_>(v))
      t.insert_or_assign(key, v.cast<bool>());
    else if (py::hasattr(v, "__index__"))
      t.insert_or_assign(key, v.cast<std::int64_t>());
    else if (py::isinstance<py::float_>(v) || py::hasattr(v, "__float__"))
      t.insert_or_assign(key, v.cast<double>());
    else if (py::isinstance<py::str>(v))
      t.insert_or_assign(key, v.cast<std::string>());
    else
      throw ConfigError(fmt::format("{}: a value of type {} has no TOML form (use numbers, booleans, strings, lists "
                                    "and dicts)", w, py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>()));
  }
  return t;
}

}  // namespace

void bind_config(py::module_& m) {
  py::class_<Config>(m, "Config", "The effective configuration of a case (the C++ Config).")
      .def("to_toml", [](const Config& c) { return to_toml(c); },
           "The full effective configuration as TOML text (what `ripples config` prints).")
      .def("validate", [](const Config& c) { validate(c); },
           "Checks the contradictions between parameters (raises ConfigError), as `ripples run` does.")
      .def("with_output", [](const Config& c, const std::string& dir) {
             Config out = c;
             out.output.dir = dir;
             return out;
           }, "A copy with output.dir set.")
      .def("with_duration", [](const Config& c, double duration) {
             Config out = c;
             out.time.duration = duration;
             return out;
           }, "A copy with time.duration set.")
      .def_property_readonly("output_dir", [](const Config& c) { return c.output.dir; })
      .def_property_readonly("duration", [](const Config& c) { return c.time.duration; });

  m.def("parse_toml", &parse_config, py::arg("text"), py::arg("origin"), py::arg("base_dir") = ".",
        "Parses a case's TOML text (ConfigError naming the key, the value and what is allowed); relative paths "
        "(bed.file, bed.csv, wind.threshold_file) are resolved against base_dir.");
  m.def("load_file", &load_config_file, py::arg("path"), "Reads and parses a case file.");
  m.def("default_config", [] { return Config{}; }, "The built-in default case.");
  m.def("dict_to_toml", [](const py::dict& d) {
          std::ostringstream os;
          os << table_of(d, "");
          return os.str();
        }, py::arg("case"),
        "A nested dict of numbers, booleans, strings, lists and dicts as TOML text (ConfigError naming a value that "
        "has no TOML form).");
}

}  // namespace ripples::python
