// One error policy: user-facing problems (bad files, bad fields, bad requests) throw
// csrd::InputError carrying where the problem is; internal invariants use CSRD_CHECK.
#pragma once

#include <stdexcept>
#include <string>

namespace csrd {

class InputError : public std::runtime_error {
 public:
  // file: the file (or "--set", "command line") the value came from; field: a JSON path
  // such as "/people/walkers_max" or a flag name; may be empty.
  InputError(std::string file, std::string field, const std::string& message);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::string field_;
};

[[noreturn]] void check_failed(const char* expr, const char* file, int line,
                               const std::string& msg);

}  // namespace csrd

#define CSRD_CHECK(cond, msg)                                            \
  do {                                                                   \
    if (!(cond)) ::csrd::check_failed(#cond, __FILE__, __LINE__, (msg)); \
  } while (0)
