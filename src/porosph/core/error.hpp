#pragma once
// Error types. Each maps to a documented process exit code (docs/reliability.md):
//   InputError       2  a case file or command-line argument is wrong; nothing was run or written
//   IoError          3  a file could not be written or read while running
//   InstabilityError 4  the simulation went unstable (NaN, escaped particle, PPE divergence)

#include <stdexcept>
#include <string>

namespace porosph {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  [[nodiscard]] virtual int exit_code() const { return 1; }
};

class InputError : public Error {
 public:
  using Error::Error;
  [[nodiscard]] int exit_code() const override { return 2; }
};

class IoError : public Error {
 public:
  using Error::Error;
  [[nodiscard]] int exit_code() const override { return 3; }
};

class InstabilityError : public Error {
 public:
  using Error::Error;
  [[nodiscard]] int exit_code() const override { return 4; }
};

}  // namespace porosph
