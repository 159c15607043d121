#include "core/output_paths.h"

#include <algorithm>

#include "core/error.h"

namespace csrd {

namespace fs = std::filesystem;

fs::path resolved_path(const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) abs = p;
  fs::path out = fs::weakly_canonical(abs, ec);
  return (ec ? abs.lexically_normal() : out).lexically_normal();
}

namespace {

// Component-wise prefix test on resolved paths (a trailing separator is an empty last
// component, which would otherwise make "a/b/" differ from "a/b").
std::vector<fs::path> components(const fs::path& p) {
  std::vector<fs::path> parts;
  for (const fs::path& c : p)
    if (!c.empty() && c != ".") parts.push_back(c);
  return parts;
}

bool within(const fs::path& p_resolved, const fs::path& folder_resolved) {
  const auto p = components(p_resolved), f = components(folder_resolved);
  return f.size() <= p.size() && std::equal(f.begin(), f.end(), p.begin());
}

std::string kind_name(InputKind k) {
  return k == InputKind::kDataset ? "dataset" : k == InputKind::kFolder ? "folder" : "file";
}

}  // namespace

bool is_same_or_within(const fs::path& p, const fs::path& folder) {
  return within(resolved_path(p), resolved_path(folder));
}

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
      if (components(out) == components(src)) refuse("is");
      if (in.kind != InputKind::kFile && within(out, src)) {
        const bool allowed = o.beside_dataset && in.kind == InputKind::kDataset &&
                             components(out.parent_path()) == components(src) &&
                             out.filename() != "dataset.json";
        if (!allowed) refuse("is inside");
      }
      if (o.replaces_contents && within(src, out)) refuse("holds");
    }
  }
}

}  // namespace csrd
