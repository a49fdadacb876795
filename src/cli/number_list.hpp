#pragma once
// Comma-separated numbers on the command line ("3,5", "0.015,0.0175"), checked once for every
// flag that takes them.
#include <sstream>
#include <string>
#include <vector>

#include "clearbag/core/errors.hpp"
#include "clearbag/core/number_text.hpp"

namespace clearbag::cli {

/// "3,5" -> {3, 5}; empty text -> {}. Throws InputError naming `flag` for an item that is not a
/// finite number.
inline std::vector<double> parse_numbers(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  if (text.empty()) return out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto v = parse_finite_number(item);
    if (!v) throw InputError(flag + ": '" + item + "' is not a number (expected e.g. 3,5)");
    out.push_back(*v);
  }
  return out;
}

}  // namespace clearbag::cli
