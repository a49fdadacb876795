// Reading a planner's JSON config file, shared by the classical and border planners (private to
// clearbag_vision). Errors name the file: InputError for a missing or malformed file, ConfigError
// (prefixed with the path) for a bad value.
#pragma once

#include <array>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "clearbag/core/errors.hpp"

namespace clearbag::vision::detail {

/// A JSON value that does not fit the field it is read into.
struct WrongValue : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// value.get_to(field), except that an integer field takes only a JSON integer within its range:
/// get_to converts a JSON float with a plain cast, undefined behaviour beyond the range (1e300).
template <typename T>
void read_value(const nlohmann::json& value, T& field) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    const bool fits =
        value.is_number_unsigned()
            ? value.get<std::uint64_t>() <=
                  static_cast<std::uint64_t>(std::numeric_limits<T>::max())
            : value.is_number_integer() &&
                  value.get<std::int64_t>() >= std::int64_t(std::numeric_limits<T>::min()) &&
                  value.get<std::int64_t>() <= std::int64_t(std::numeric_limits<T>::max());
    if (!fits) throw WrongValue("expected an integer in the range of the field's type");
    field = static_cast<T>(value.is_number_unsigned() ? value.get<std::uint64_t>()
                                                      : value.get<std::int64_t>());
  } else {
    value.get_to(field);
  }
}

/// The same for each element of a fixed-size array (the JSON array must have N elements).
template <typename T, std::size_t N>
void read_value(const nlohmann::json& value, std::array<T, N>& field) {
  if (!value.is_array() || value.size() != N)
    throw WrongValue("expected an array of " + std::to_string(N) + " elements");
  for (std::size_t i = 0; i < N; ++i) read_value(value[i], field[i]);
}

/// Reads the JSON object j key by key for the config type named `type` (for messages):
/// `read_key(key, value)` sets the field named key and returns true, or returns false for an
/// unknown key. Throws ConfigError for a non-object, an unknown key ("type: unknown key 'k'") or a
/// value of the wrong type ("type.k: wrong type (...)"). The planners' from_json functions build
/// read_key from their X-macro field lists with CLEARBAG_CONFIG_READ_FIELD.
template <typename ReadKey>
void read_config_keys(const nlohmann::json& j, const std::string& type, ReadKey read_key) {
  if (!j.is_object()) throw ConfigError(type + ": expected a JSON object, got " + j.dump());
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    try {
      known = read_key(key, value);
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(type + "." + key + ": wrong type (" + value.dump() + "): " + e.what());
    } catch (const WrongValue& e) {
      throw ConfigError(type + "." + key + ": wrong type (" + value.dump() + "): " + e.what());
    }
    if (!known) throw ConfigError(type + ": unknown key '" + key + "'");
  }
}

/// One X-macro entry of a read_key lambda with parameters (key, value) and the config `c`.
#define CLEARBAG_CONFIG_READ_FIELD(f) \
  if (key == #f) {                    \
    detail::read_value(value, c.f);   \
    return true;                      \
  }

/// Parses the JSON file at `path` and converts it with `from_json` (which throws ConfigError).
template <typename FromJson>
auto load_json_config(const std::string& path, FromJson from_json) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": config file not found or unreadable");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + e.what() + ")");
  }
  try {
    return from_json(j);
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
}

}  // namespace clearbag::vision::detail
