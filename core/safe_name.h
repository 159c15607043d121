// Names that become file or folder names (scene config names in dataset ids, method and
// submission names in report folders, board names): a safe character set, so a name can
// never climb out of the folder it is placed in.
#pragma once

#include <string>

namespace csrd {

// 1-64 characters from [A-Za-z0-9_.+-], not starting with '.' or '-'. Empty string when
// `name` is safe, else why not.
std::string unsafe_name_reason(const std::string& name);

// InputError(file, field, ...) when `name` is not safe.
void check_safe_name(const std::string& name, const std::string& file, const std::string& field);

}  // namespace csrd
