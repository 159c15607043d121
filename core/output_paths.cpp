#include "core/output_paths.h"

#include <algorithm>

#include "core/error.h"

namespace csrd {

namespace fs = std::filesystem;

fs::path resolved_path(const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) abs = p;
  const fs::path canonical = fs::weakly_canonical(abs, ec);
  fs::path out = (ec ? abs : canonical).lexically_normal();
  // "a/b/" and "a/b" name one folder: drop the empty last component of a trailing separator.
  if (!out.has_filename() && out.has_relative_path()) out = out.parent_path();
  return out;
}

namespace {

// Component-wise prefix test on resolved paths ("a/bc" is not inside "a/b").
bool within(const fs::path& p_resolved, const fs::path& folder_resolved) {
  auto p = p_resolved.begin();
  for (auto f = folder_resolved.begin(); f != folder_resolved.end(); ++f, ++p)
    if (p == p_resolved.end() || *p != *f) return false;
  return true;
}

std::string kind_name(InputKind k) {
  return k == InputKind::kDataset ? "dataset" : k == InputKind::kFolder ? "folder" : "file";
}

}  // namespace

void check_outputs_avoid_inputs(const std::vector<OutputPath>& outputs,
                                const std::vector<InputPath>& inputs) {
  for (const OutputPath& o : outputs) {
    if (o.path.empty()) continue;
    const fs::path out = resolved_path(o.path);
    for (const InputPath& in : inputs) {
      if (in.path.empty()) continue;
      const fs::path src = resolved_path(in.path);
      auto refuse = [&](const std::string& how) {
        throw InputError("command line", o.field,
                         "'" + o.path.string() + "' " + how + " the input " + kind_name(in.kind) +
                             " '" + in.path.string() + "' (" + in.field +
                             "): csrd never writes over what it reads; choose another " + o.field);
      };
      if (out == src) refuse("is");
      if (in.kind != InputKind::kFile && within(out, src)) {
        const bool allowed = o.beside_dataset && in.kind == InputKind::kDataset &&
                             out.parent_path() == src && out.filename() != "dataset.json";
        if (!allowed) refuse("is inside");
      }
      if (o.replaces_contents && within(src, out)) refuse("holds");
    }
  }
}

}  // namespace csrd
