#pragma once
// A decimal integer that is the whole text ("12", "-3"), or nothing ("", "12a", "1.5", out
// of int's range): for environment values and list items that must be exactly a number.
#include <cstddef>
#include <exception>
#include <optional>
#include <string>

namespace gei {

inline std::optional<int> wholeInt(const std::string& text) {
  std::size_t used = 0;
  try {
    const int value = std::stoi(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
    // not a number, or out of range: nothing
  }
  return std::nullopt;
}

}  // namespace gei
