// Which frames of a dataset a command works on: one split ("train" or "test") or every
// frame ("all"). Parsed and checked once, where the name comes in (a command line, a
// baseline file); every layer below takes this type.
#pragma once

#include <string>

namespace csrd {

class Split {
 public:
  Split() = default;  // every frame
  // From a command line's --split; InputError("command line", "--split") for another name.
  Split(const std::string& name);  // NOLINT: implicit, as "test" reads best at call sites
  Split(const char* name) : Split(std::string(name)) {}  // NOLINT
  // From a file's field; the InputError names them.
  static Split parse(const std::string& name, const std::string& file, const std::string& field);
  static Split all() { return Split(); }

  bool is_all() const { return name_ == "all"; }
  // Whether a frame of `frame_split` ("train" or "test") belongs to it.
  bool contains(const std::string& frame_split) const { return is_all() || frame_split == name_; }
  const std::string& name() const { return name_; }
  bool operator==(const Split& o) const { return name_ == o.name_; }
  bool operator!=(const Split& o) const { return name_ != o.name_; }

 private:
  std::string name_ = "all";
};

}  // namespace csrd
