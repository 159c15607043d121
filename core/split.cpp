#include "core/split.h"

#include "core/error.h"

namespace csrd {

Split Split::parse(const std::string& name, const std::string& file, const std::string& field) {
  if (name != "all" && name != "train" && name != "test")
    throw InputError(file, field, "expected all, train or test, got \"" + name + "\"");
  Split s;
  s.name_ = name;
  return s;
}

Split::Split(const std::string& name) : Split(parse(name, "command line", "--split")) {}

}  // namespace csrd
