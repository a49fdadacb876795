// Reading a planner's JSON config file, shared by the classical and border planners (private to
// clearbag_vision). Errors name the file: InputError for a missing or malformed file, ConfigError
// (prefixed with the path) for a bad value.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "clearbag/core/errors.hpp"

namespace clearbag::vision::detail {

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
