#pragma once
// Small helpers shared by test files (tests/ is on every test target's include path):
// fresh temporary folders, the message of an expected InputError or ConfigError, a file's contents.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "clearbag/core/errors.hpp"

namespace clearbag::test {

/// A fresh, empty folder /tmp/clearbag_<name>_<pid> (removed first if it exists), created.
inline std::filesystem::path temp_dir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d =
      fs::temp_directory_path() / ("clearbag_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The message of the InputError `f` throws, or "" when it throws none (other exceptions pass).
inline std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// The message of the ConfigError `f` throws, or "" when it throws none or another InputError.
inline std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const InputError&) {
  }
  return "";
}

/// The whole contents of a text file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace clearbag::test
