#include "core/dataset_verify.h"

#include <set>

#include "core/annotation.h"
#include "core/atomic_file.h"
#include "core/dataset_manifest.h"
#include "core/dataset_progress.h"
#include "core/error.h"
#include "core/sha256.h"

namespace csrd {

namespace fs = std::filesystem;

namespace {

std::string missing_frames_text(const std::vector<int>& frames) {
  std::string text;
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (!text.empty()) text += ", ";
    text += j > i ? std::to_string(frames[i]) + ".." + std::to_string(frames[j])
                  : std::to_string(frames[i]);
    i = j + 1;
  }
  return text;
}

// The files frame `frame` must list: its annotation, and with images the RGB, depth and
// id image of every rendered view and of the top view.
std::vector<std::string> expected_files(const DatasetManifest& m, int frame) {
  const std::string stem = frame_stem(frame);
  std::vector<std::string> files = {"frames/" + stem + ".json"};
  if (!m.has_images) return files;
  const std::string ext = m.image_format.empty() ? "jpg" : m.image_format;
  std::vector<std::string> folders = {"top"};
  for (int k = 1; k <= m.num_views; ++k) folders.push_back("view" + std::to_string(k));
  for (const auto& folder : folders) {
    files.push_back("images/" + folder + "/" + stem + "." + ext);
    files.push_back("depth/" + folder + "/" + stem + ".exr");
    files.push_back("ids/" + folder + "/" + stem + ".png");
  }
  return files;
}

}  // namespace

VerifyReport verify_dataset(const fs::path& root, const std::function<void(int, int)>& progress) {
  VerifyReport report;
  auto problem = [&](std::string file, std::string check, std::string detail) {
    report.problems.push_back({std::move(file), std::move(check), std::move(detail)});
  };
  if (!fs::is_directory(root)) {
    problem("", "manifest", "no such folder");
    return report;
  }
  const bool unfinished = fs::is_directory(root / kProgressDir);
  if (!fs::exists(root / "dataset.json")) {
    problem("dataset.json", "manifest",
            unfinished ? "missing: generation was interrupted or is still running (" +
                             std::string(kProgressDir) +
                             "/ holds its progress); finish it with the same csrd generate "
                             "command plus --resume"
                       : "missing: not a csrd dataset");
    return report;
  }
  DatasetManifest m;
  try {
    m = read_dataset_manifest(root);
  } catch (const InputError& e) {
    problem("dataset.json", "manifest", e.what());
    return report;
  }
  report.dataset_id = m.dataset_id;
  report.total_frames = m.total_frames;
  report.frames = static_cast<int>(m.frames.size());
  if (unfinished)
    problem(kProgressDir, "completeness",
            "a run into this folder was interrupted after dataset.json was last written; "
            "finish it with --resume");

  std::vector<int> missing;
  for (int f = 0, k = 0; f < m.total_frames; ++f) {
    if (k < static_cast<int>(m.frames.size()) && m.frames[k].frame == f)
      ++k;
    else
      missing.push_back(f);
  }
  if (!missing.empty())
    problem("dataset.json", "completeness",
            std::to_string(missing.size()) + " of " + std::to_string(m.total_frames) +
                " frames are not in the dataset: " + missing_frames_text(missing));

  std::set<std::string> listed;
  int n = 0;
  for (const auto& f : m.frames) {
    for (const auto& rel : expected_files(m, f.frame))
      if (!f.files_sha256.count(rel))
        problem("dataset.json", "completeness",
                "frame " + std::to_string(f.frame) + " does not list " + rel);
    for (const auto& [rel, sha] : f.files_sha256) {
      listed.insert(rel);
      report.files++;
      const fs::path path = root / rel;
      if (!fs::is_regular_file(path)) {
        problem(rel, "missing file",
                "listed by dataset.json (frame " + std::to_string(f.frame) + ") but not on disk");
        continue;
      }
      const std::string actual = sha256_file_hex(path);
      if (actual != sha) {
        problem(rel, "checksum", "SHA-256 is " + actual + ", dataset.json says " + sha);
        continue;
      }
      if (rel.rfind("frames/", 0) == 0) {
        try {
          const FrameAnnotation a = read_frame_annotation(path);
          if (a.frame != f.frame)
            problem(rel, "frame schema",
                    "holds frame " + std::to_string(a.frame) + ", dataset.json lists it as frame " +
                        std::to_string(f.frame));
          if (a.split != f.split)
            problem(rel, "frame schema", "split is " + a.split + ", dataset.json says " + f.split);
          if (static_cast<int>(a.views.size()) != m.num_views)
            problem(rel, "frame schema",
                    std::to_string(a.views.size()) + " views, dataset.json says " +
                        std::to_string(m.num_views));
        } catch (const InputError& e) {
          problem(rel, "frame schema", e.what());
        }
      }
    }
    if (progress) progress(++n, report.frames);
  }

  for (const char* sub : {"frames", "images", "depth", "ids"}) {
    if (!fs::is_directory(root / sub)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root / sub)) {
      if (!e.is_regular_file()) continue;
      const std::string rel = fs::relative(e.path(), root).generic_string();
      if (listed.count(rel)) continue;
      problem(rel, "stray file",
              is_atomic_temp_path(e.path())
                  ? "temporary file of an interrupted write (removed by --resume)"
                  : "not listed by dataset.json");
    }
  }
  return report;
}

}  // namespace csrd
