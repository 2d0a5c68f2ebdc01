// _capbench: the C++ side of the Python package capbench (python/capbench/__init__.py
// adds the Gymnasium-shaped environment on top). Every entry point wraps the library
// the CLI runs, so that a result from Python is the result of the same command.
#include <cmath>
#include <sstream>

#include "bindings.hpp"
#include "capbench/version.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench::python {

namespace {

std::string value_text(const py::handle& v) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  // repr of a float is its shortest round-trip spelling, as --set would take it.
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string out = "[";
    bool first = true;
    for (const auto& x : v.cast<py::sequence>()) {
      out += (first ? "" : ",") + value_text(x);
      first = false;
    }
    return out + "]";
  }
  throw py::type_error("a setting's value must be a str, bool, int, float or list, not " +
                       py::str(py::type::of(v)).cast<std::string>());
}

}  // namespace

KeyValues settings_of(const py::object& settings) {
  KeyValues out;
  if (settings.is_none()) return out;
  if (py::isinstance<py::dict>(settings)) {
    for (const auto& [k, v] : settings.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) throw py::type_error("a setting's key must be a str");
      out.emplace_back(k.cast<std::string>(), value_text(v));
    }
    return out;
  }
  if (py::isinstance<py::str>(settings)) throw py::type_error("settings: give a dict {KEY: VALUE} or a list of 'KEY=VALUE'");
  for (const auto& item : settings.cast<py::sequence>()) {
    const auto kv = item.cast<std::string>();
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("<python>", "settings", "'" + kv + "': expected KEY=VALUE");
    out.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  return out;
}

py::object to_python(const nlohmann::ordered_json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

Pose2 pose_of(const py::sequence& s, const std::string& what, bool yaw_optional, bool* has_yaw) {
  const auto n = s.size();
  if (n != 3 && !(yaw_optional && n == 2))
    throw InputError("<python>", what, yaw_optional ? "needs (x, y) or (x, y, yaw)" : "needs (x, y, yaw)");
  Pose2 p;
  p.x = s[0].cast<double>();
  p.y = s[1].cast<double>();
  p.yaw = n == 3 ? s[2].cast<double>() : 0.0;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw))
    throw InputError("<python>", what, "must be finite numbers");
  if (has_yaw) *has_yaw = n == 3;
  return p;
}

std::shared_ptr<const World> with_ground_settings(const std::shared_ptr<World>& world, const KeyValues& set) {
  std::shared_ptr<World> copy;
  for (const auto& [key, value] : set) {
    if (key.rfind("ground.", 0) != 0) continue;
    if (!copy) copy = std::make_shared<World>(*world);
    apply_ground_setting(copy->contact, key, value);
  }
  return copy ? std::shared_ptr<const World>(copy) : std::shared_ptr<const World>(world);
}

}  // namespace capbench::python

PYBIND11_MODULE(_capbench, m) {
  namespace py = pybind11;
  using namespace capbench::python;
  m.doc() = "capbench: worlds, plans, episodes and a step-wise environment of the Bullet Scout benchmark";
  // Bad input (the file, field and rule of the CLI's exit-2 line) is a ValueError.
  py::register_exception<capbench::InputError>(m, "InputError", PyExc_ValueError);
  m.attr("SOURCE_DIR") = CAPBENCH_SOURCE_DIR;
  // capbench --version's: the version, and the ABI a plugin for load_plugin must be built for.
  m.attr("__version__") = CAPBENCH_VERSION_STRING;
  m.attr("PLUGIN_ABI") = CAPBENCH_PLANNER_PLUGIN_ABI;
  bind_world(m);
  bind_plan(m);
  bind_episode(m);
  bind_env(m);
}
