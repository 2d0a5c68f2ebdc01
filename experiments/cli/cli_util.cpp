#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "capbench/experiments/cli.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {

std::vector<double> parse_numbers(const std::string& text, const std::string& option, std::size_t min_n,
                                  std::size_t max_n) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t pos = 0;
      const double v = std::stod(item, &pos);
      while (pos < item.size() && std::isspace(static_cast<unsigned char>(item[pos]))) ++pos;
      if (pos != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw InputError("<cli>", option, "'" + text + "': '" + item + "' is not a finite number");
    }
  }
  if (out.size() < min_n || out.size() > max_n) {
    std::ostringstream s;
    s << "'" << text << "': expected " << min_n;
    if (max_n != min_n) s << " to " << max_n;
    s << " comma-separated numbers";
    throw InputError("<cli>", option, s.str());
  }
  return out;
}

Pose2 parse_pose(const std::string& text, const std::string& option, bool yaw_optional) {
  const auto v = parse_numbers(text, option, yaw_optional ? 2 : 3, 3);
  return {v[0], v[1], v.size() > 2 ? v[2] : 0.0};
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw RunError("cannot write " + path);
    f << text;
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw RunError("cannot write " + path + " (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw RunError("cannot write " + path + ": " + ec.message());
  }
}

}  // namespace capbench
