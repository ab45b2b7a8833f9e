#pragma once
// The one exception type of the library: every bad input (missing file, corrupt checkpoint, impossible option)
// surfaces as an artvs::Error whose message names the problem.
#include <stdexcept>
#include <string>

namespace artvs {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace artvs
