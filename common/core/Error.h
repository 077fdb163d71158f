#pragma once
// Errors for bad input: every message names where (file, line, field or
// message) and what was expected, so a user can fix the input without reading
// code.
#include <stdexcept>
#include <string>

namespace gei {

// Bad input from a file, a command line or a message. Processes turn it into
// exit code 2 (see common/core/ExitCode.h).
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

// "file:line: message" (line omitted when 0).
std::string locate(const std::string& file, int line, const std::string& message);

}  // namespace gei
