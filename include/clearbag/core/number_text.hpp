#pragma once
// One reading of a number written as text (flags, look overrides): the whole text, finite.
#include <cmath>
#include <exception>
#include <optional>
#include <string>

namespace clearbag {

/// "0.015" -> 0.015; nullopt for text that is not wholly a finite number ("", "3x", "nan",
/// "1e999").
inline std::optional<double> parse_finite_number(const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace clearbag
