#pragma once
// Errors. Two kinds (see docs/conventions.md):
//  - orrery::Error: a run-time failure caused by input (a file, a parameter, a script,
//    a CLI argument). Its message names the thing, the value, the valid range and the
//    source. Callers report it and carry on or exit with status 1.
//  - contract violations (programmer errors, e.g. a stale entity handle) throw
//    orrery::ContractError, so that hosts and Lua see them loudly instead of aliasing.
#include <stdexcept>
#include <string>

namespace orrery {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

class ContractError : public std::logic_error {
 public:
  explicit ContractError(const std::string& what) : std::logic_error(what) {}
};

}  // namespace orrery
