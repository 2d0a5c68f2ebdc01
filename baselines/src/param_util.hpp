#pragma once
// KEY=VALUE parsing for the baselines' config structs (internal).
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

#include "capbench/worlds/error.hpp"

namespace capbench::param {

inline double to_double(const std::string& key, const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v))
    throw InputError("<cli>", "--param", key + "=" + value + ": not a finite number");
  return v;
}

inline long to_int(const std::string& key, const std::string& value) {
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || end != value.c_str() + value.size())
    throw InputError("<cli>", "--param", key + "=" + value + ": not an integer");
  return v;
}

inline bool to_bool(const std::string& key, const std::string& value) {
  if (value == "true" || value == "1") return true;
  if (value == "false" || value == "0") return false;
  throw InputError("<cli>", "--param", key + "=" + value + ": must be true or false");
}

[[noreturn]] inline void unknown(const std::string& component, const std::string& key, const std::string& known) {
  throw InputError("<cli>", "--param", "unknown " + component + " key '" + key + "' (known: " + known + ")");
}

// Validation helper: "<config>", "pf_rrt.steer_m", "= -1: must be > 0".
inline void require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (ok) return;
  std::ostringstream s;
  s << "= " << value << ": " << rule;
  throw InputError("<config>", field, s.str());
}

}  // namespace capbench::param
