#pragma once
// Typed errors for bad user input. The CLI turns an InputError into exit code 2
// and one line; internal invariants use assertions instead.
#include <stdexcept>
#include <string>

namespace capbench {

class InputError : public std::runtime_error {
 public:
  // file: the offending file (or "<cli>" for arguments); field: dotted path of the
  // offending entry ("terrain.resolution"), may be empty; line: 1-based, 0 if unknown.
  InputError(std::string file, std::string field, std::string rule, int line = 0);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& rule() const { return rule_; }
  int line() const { return line_; }

 private:
  std::string file_, field_, rule_;
  int line_;
};

}  // namespace capbench
