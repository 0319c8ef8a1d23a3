#pragma once
// Error types. InputError is bad user input (exit code 2); RunError is a failure while running
// (exit code 1). Both carry a one-line message meant for the user.
#include <stdexcept>
#include <string>

namespace intrude {

class InputError : public std::runtime_error {
 public:
  // key: the dotted scenario key or flag; value: what was given; allowed: what would be accepted.
  InputError(std::string key, std::string value, std::string allowed)
      : std::runtime_error(key + " = " + value + ": " + allowed),
        key_(std::move(key)), value_(std::move(value)), allowed_(std::move(allowed)) {}

  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string key_, value_, allowed_;
};

class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace intrude
