#pragma once
/// The one pattern for reading and writing a config struct as JSON, header-only for the modules
/// and edges that use nlohmann-json (the control library itself stays Eigen-only).
///
/// A config type lists its fields once in an X-macro; the reader is a read_key function built
/// from that list with CLEARBAG_CONFIG_READ_FIELD and run by read_config_keys, the writer applies
/// CLEARBAG_CONFIG_WRITE_FIELD to the same list, so reading and writing cannot drift apart.
/// Missing keys keep their defaults. Errors name the field's path ("executor.controller.kd"):
/// "path.key: unknown field", "path.key: expected an array of 6 numbers, got [1,2]". A file's
/// errors are prefixed with the file (load_json_config).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "clearbag/core/errors.hpp"

namespace clearbag::detail {

/// A JSON value that does not fit the field it is read into; the message says what was expected.
struct WrongValue : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// value into field. A number field takes only a JSON number, an integer field only a JSON
/// integer within its range (nlohmann's get_to converts a float with a plain cast, undefined
/// beyond the range), a bool only true or false, a string only a string.
template <typename T>
void read_value(const nlohmann::json& value, T& field) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!value.is_boolean()) throw WrongValue("expected true or false");
    field = value.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    constexpr auto max_u = static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    bool fits = false;
    if (value.is_number_unsigned()) {
      fits = value.get<std::uint64_t>() <= max_u;
    } else if (value.is_number_integer()) {
      const std::int64_t v = value.get<std::int64_t>();
      fits = std::is_signed_v<T> ? v >= std::int64_t(std::numeric_limits<T>::min()) &&
                                       v <= std::int64_t(std::numeric_limits<T>::max())
                                 : v >= 0 && static_cast<std::uint64_t>(v) <= max_u;
    }
    if (!fits) throw WrongValue("expected an integer in the range of the field's type");
    field = static_cast<T>(value.is_number_unsigned() ? value.get<std::uint64_t>()
                                                      : value.get<std::int64_t>());
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!value.is_number()) throw WrongValue("expected a number");
    field = value.get<T>();
  } else {
    static_assert(std::is_same_v<T, std::string>, "no JSON reader for this field type");
    if (!value.is_string()) throw WrongValue("expected a string");
    field = value.get<std::string>();
  }
}

/// Each element of a fixed-size array (the JSON array must have N elements).
template <typename T, std::size_t N>
void read_value(const nlohmann::json& value, std::array<T, N>& field) {
  if (!value.is_array() || value.size() != N)
    throw WrongValue("expected an array of " + std::to_string(N) + " elements");
  for (std::size_t i = 0; i < N; ++i) read_value(value[i], field[i]);
}

/// A fixed-size Eigen vector: an array of N numbers.
template <int N>
void read_value(const nlohmann::json& value, Eigen::Matrix<double, N, 1>& field) {
  bool ok = value.is_array() && static_cast<int>(value.size()) == N;
  for (int i = 0; ok && i < N; ++i) ok = value[i].is_number();
  if (!ok) throw WrongValue("expected an array of " + std::to_string(N) + " numbers");
  for (int i = 0; i < N; ++i) field[i] = value[i].get<double>();
}

/// An optional number: null clears it.
inline void read_value(const nlohmann::json& value, std::optional<double>& field) {
  if (value.is_null()) {
    field.reset();
  } else if (value.is_number()) {
    field = value.get<double>();
  } else {
    throw WrongValue("expected a number or null");
  }
}

/// A field as JSON, in the form read_value reads.
template <typename T>
nlohmann::json write_value(const T& field) {
  return nlohmann::json(field);
}
template <int N>
nlohmann::json write_value(const Eigen::Matrix<double, N, 1>& field) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < N; ++i) a.push_back(field[i]);
  return a;
}
inline nlohmann::json write_value(const std::optional<double>& field) {
  return field ? nlohmann::json(*field) : nlohmann::json(nullptr);
}

/// "path.key" ("key" at the top level).
inline std::string field_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

/// Reads the JSON object j key by key for the config at `path` (for messages): `read_key(key,
/// value)` sets the field named key and returns true, or returns false for an unknown key.
/// Throws ConfigError (an InputError) for a non-object ("path: expected a JSON object"), an
/// unknown key ("path.key: unknown field") or a value that does not fit ("path.key: expected ...,
/// got V").
/// A nested config is read by a read_key that calls read_config_keys with field_path(path, key).
template <typename ReadKey>
void read_config_keys(const nlohmann::json& j, const std::string& path, ReadKey read_key) {
  if (!j.is_object())
    throw ConfigError((path.empty() ? std::string("the configuration") : path) +
                      ": expected a JSON object, got " + j.dump());
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    try {
      known = read_key(key, value);
    } catch (const WrongValue& e) {
      throw ConfigError(field_path(path, key) + ": " + e.what() + ", got " + value.dump());
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(field_path(path, key) + ": wrong type, got " + value.dump() + " (" +
                        e.what() + ")");
    }
    if (!known) throw ConfigError(field_path(path, key) + ": unknown field");
  }
}

/// One X-macro entry of a read_key lambda with parameters (key, value) and the config `c`.
#define CLEARBAG_CONFIG_READ_FIELD(f)           \
  if (key == #f) {                              \
    ::clearbag::detail::read_value(value, c.f); \
    return true;                                \
  }

/// One X-macro entry of a writer that fills the JSON object `j` from the config `c`.
#define CLEARBAG_CONFIG_WRITE_FIELD(f) j[#f] = ::clearbag::detail::write_value(c.f);

/// Defines `void READ(const nlohmann::json& j, const std::string& path, T& c)` and
/// `nlohmann::json WRITE(const T& c)` for a flat struct T whose fields FIELDS lists.
#define CLEARBAG_CONFIG_FLAT_JSON(READ, WRITE, T, FIELDS)                    \
  inline void READ(const nlohmann::json& j, const std::string& path, T& c) { \
    ::clearbag::detail::read_config_keys(                                    \
        j, path, [&c](const std::string& key, const nlohmann::json& value) { \
          FIELDS(CLEARBAG_CONFIG_READ_FIELD)                                 \
          return false;                                                      \
        });                                                                  \
  }                                                                          \
  inline nlohmann::json WRITE(const T& c) {                                  \
    nlohmann::json j = nlohmann::json::object();                             \
    FIELDS(CLEARBAG_CONFIG_WRITE_FIELD)                                      \
    return j;                                                                \
  }

/// Parses the JSON file at `path` and converts it with `from_json`; every error names the file
/// ("PATH: executor.hold_s: expected a number, got \"x\""). `what` names the file's kind for a
/// missing file ("the control config file"). A ConfigError (a value out of range) stays one.
template <typename FromJson>
auto load_json_config(const std::string& path, const std::string& what, FromJson from_json) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open " + what);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  try {
    return from_json(j);
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace clearbag::detail
