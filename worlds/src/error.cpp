#include "capbench/worlds/error.hpp"

namespace capbench {
namespace {
std::string compose(const std::string& file, const std::string& field, const std::string& rule, int line) {
  std::string m = file;
  if (line > 0) m += ":" + std::to_string(line);
  m += ": ";
  if (!field.empty()) m += field + ": ";
  m += rule;
  return m;
}
}  // namespace

InputError::InputError(std::string file, std::string field, std::string rule, int line)
    : std::runtime_error(compose(file, field, rule, line)),
      file_(std::move(file)),
      field_(std::move(field)),
      rule_(std::move(rule)),
      line_(line) {}

}  // namespace capbench
