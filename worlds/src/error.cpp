#include "capbench/worlds/error.hpp"

namespace capbench {
namespace {
std::string compose(const std::string& file, const std::string& field, const std::string& rule, int line) {
  std::string m = file;
  if (line > 0) m += ":" + std::to_string(line);
  m += ": ";
  if (!field.empty()) m += field + ": ";
  m += rule;
  // The CLI prints the message as one line: quoted user text (a YAML key, a token of a
  // file) may hold newlines or other control bytes, which are escaped.
  std::string out;
  out.reserve(m.size());
  for (const char c : m) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
    } else {
      static const char hex[] = "0123456789abcdef";
      out += u == '\n' ? std::string("\\n") : std::string("\\x") + hex[u >> 4] + hex[u & 15];
    }
  }
  return out;
}
}  // namespace

InputError::InputError(std::string file, std::string field, std::string rule, int line)
    : std::runtime_error(compose(file, field, rule, line)),
      file_(std::move(file)),
      field_(std::move(field)),
      rule_(std::move(rule)),
      line_(line) {}

}  // namespace capbench
