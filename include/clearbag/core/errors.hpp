#pragma once
/// Errors at the edges of clearbag (files, flags, configuration).
///
/// Inside control loops clearbag reports a status enum, never an exception. At start-up and at file
/// boundaries it throws one of these, with a message that names the file or field at fault, what
/// was expected and what was found. The CLI maps InputError to exit code 2.

#include <stdexcept>
#include <string>

namespace clearbag {

/// Bad input from outside: a missing or corrupt file, a wrong shape or dtype, a NaN value, a flag
/// out of range. The message names the input.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A configuration field out of its valid range (thrown by the config structs' validate()).
class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace clearbag
