#include "core/dataset_merge.h"
#include "core/output_paths.h"

#include <map>

#include "core/dataset_progress.h"
#include "core/error.h"
#include "core/sha256.h"

namespace csrd {

namespace fs = std::filesystem;

namespace {

// "3..5, 9" for {3, 4, 5, 9}.
std::string frame_list(const std::vector<int>& frames) {
  std::string text;
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (!text.empty()) text += ", ";
    text += std::to_string(frames[i]);
    if (j > i) text += ".." + std::to_string(frames[j]);
    i = j + 1;
    if (text.size() > 200) {
      text += ", ...";
      break;
    }
  }
  return text;
}

DatasetManifest read_shard(const fs::path& shard) {
  if (!fs::exists(shard / "dataset.json") && fs::is_directory(shard / kProgressDir))
    throw InputError(shard.string(), "",
                     "unfinished shard (its run was interrupted, there is no dataset.json yet): "
                     "finish it first with the same csrd generate command plus --resume");
  return read_dataset_manifest(shard);
}

bool same_folder(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a) && fs::exists(b) && fs::equivalent(a, b, ec);
}

}  // namespace

MergeSummary merge_datasets(const fs::path& out, const std::vector<fs::path>& shards,
                            bool allow_partial, const std::function<void(int, int)>& progress) {
  if (shards.empty()) throw InputError("csrd merge", "", "name at least one shard folder");
  // OUT may be one of the shards (merging into it is documented), never a folder inside a
  // shard or one holding a shard.
  for (const auto& s : shards) {
    if (resolved_path(s) == resolved_path(out)) continue;
    check_outputs_avoid_inputs({{out, "OUT", false, /*replaces_contents=*/true}},
                               {{s, "SHARD", InputKind::kDataset}});
  }
  std::vector<DatasetManifest> manifests;
  for (const auto& s : shards) manifests.push_back(read_shard(s));

  DatasetManifest header = manifests[0];
  header.frames.clear();
  const Json header_json = to_json(header);
  struct Source {
    size_t shard;
    ManifestFrame frame;
  };
  std::map<int, Source> sources;
  for (size_t i = 0; i < shards.size(); ++i) {
    DatasetManifest h = manifests[i];
    const std::string file = (shards[i] / "dataset.json").string();
    if (h.dataset_id != header.dataset_id)
      throw InputError(file, "dataset_id",
                       "shard of another dataset: " + h.dataset_id + ", but " + shards[0].string() +
                           " holds " + header.dataset_id);
    std::vector<ManifestFrame> frames = std::move(h.frames);
    h.frames.clear();
    if (to_json(h) != header_json)
      throw InputError(file, "",
                       "same dataset id as " + shards[0].string() +
                           " but a different manifest header (config, version)");
    for (auto& f : frames) {
      auto it = sources.find(f.frame);
      if (it != sources.end()) {
        if (it->second.frame.files_sha256 != f.files_sha256)
          throw InputError(file, "frames",
                           "frame " + std::to_string(f.frame) + " differs from " +
                               shards[it->second.shard].string() + "'s copy");
        continue;
      }
      const int frame = f.frame;
      sources.emplace(frame, Source{i, std::move(f)});
    }
  }
  std::vector<int> missing;
  for (int f = 0; f < header.total_frames; ++f)
    if (!sources.count(f)) missing.push_back(f);
  if (!missing.empty() && !allow_partial)
    throw InputError("csrd merge", "",
                     "the shards leave out " + std::to_string(missing.size()) + " of " +
                         std::to_string(header.total_frames) + " frames (" + frame_list(missing) +
                         "); generate them or name the missing shards");

  DatasetProgress state(out, header, /*overwrite=*/false);
  MergeSummary summary;
  summary.dataset_id = header.dataset_id;
  summary.total_frames = header.total_frames;
  int n = 0;
  for (const auto& [frame, source] : sources) {
    ++n;
    const ManifestFrame* have = state.done(frame);
    if ((have && have->files_sha256 == source.frame.files_sha256) ||
        same_folder(out, shards[source.shard])) {
      summary.frames_skipped++;
      if (!have) state.record(source.frame);
      continue;
    }
    for (const auto& [rel, sha] : source.frame.files_sha256) {
      const fs::path from = shards[source.shard] / rel;
      if (!fs::is_regular_file(from))
        throw InputError(from.string(), "", "listed by the shard's dataset.json but missing");
      const std::string bytes = read_file_bytes(from);
      const std::string actual = sha256_hex(bytes);
      if (actual != sha)
        throw InputError(from.string(), "",
                         "damaged: SHA-256 " + actual + ", the shard's dataset.json says " + sha);
      fs::create_directories((out / rel).parent_path());
      write_file_atomic(out / rel, bytes);
      summary.files_copied++;
    }
    state.record(source.frame);
    summary.frames_copied++;
    if (progress) progress(n, static_cast<int>(sources.size()));
  }
  summary.complete = state.finish().complete();
  return summary;
}

}  // namespace csrd
