#include "core/error.h"

#include <sstream>

namespace csrd {

namespace {
std::string compose(const std::string& file, const std::string& field, const std::string& msg) {
  std::ostringstream out;
  if (!file.empty()) out << file;
  if (!field.empty()) out << (file.empty() ? "" : ": ") << "field '" << field << "'";
  if (!file.empty() || !field.empty()) out << ": ";
  out << msg;
  return out.str();
}
}  // namespace

InputError::InputError(std::string file, std::string field, const std::string& message)
    : std::runtime_error(compose(file, field, message)),
      file_(std::move(file)),
      field_(std::move(field)) {}

void check_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::ostringstream out;
  out << "internal error: check '" << expr << "' failed at " << file << ":" << line << ": " << msg;
  throw std::logic_error(out.str());
}

}  // namespace csrd
