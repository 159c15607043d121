#include "core/safe_name.h"

#include "core/error.h"

namespace csrd {

std::string unsafe_name_reason(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.size() > 64) return "is longer than 64 characters";
  if (name[0] == '.' || name[0] == '-') return "starts with '" + name.substr(0, 1) + "'";
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '+' || c == '-';
    if (!ok) {
      const std::string shown = c >= 32 && c < 127 ? std::string(1, c) : "\\x" + std::to_string(c);
      return "contains '" + shown + "'";
    }
  }
  return "";
}

void check_safe_name(const std::string& name, const std::string& file, const std::string& field) {
  const std::string why = unsafe_name_reason(name);
  if (!why.empty())
    throw InputError(file, field,
                     "'" + name + "' " + why +
                         ": names become file names, so they use letters, digits and _ . + - "
                         "only (at most 64, not starting with . or -)");
}

}  // namespace csrd
