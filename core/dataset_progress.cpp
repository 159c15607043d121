#include "core/dataset_progress.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"

namespace csrd {

namespace fs = std::filesystem;

namespace {

bool files_present(const fs::path& root, const ManifestFrame& f) {
  for (const auto& [path, sha] : f.files_sha256)
    if (!fs::is_regular_file(root / path)) return false;
  return !f.files_sha256.empty();
}

Json record_json(const std::string& dataset_id, const ManifestFrame& f) {
  Json j;
  j["dataset_id"] = dataset_id;
  const Json frame = to_json(f);
  for (auto& [k, v] : frame.items()) j[k] = v;
  return j;
}

// The manifest goes first: a removal cut short must not leave a dataset.json that lists
// removed files.
void remove_dataset(const fs::path& root) {
  fs::remove(root / "dataset.json");
  for (const char* sub : {"frames", "images", "depth", "ids", kProgressDir})
    fs::remove_all(root / sub);
}

// The dataset id of a completion record, "" if it is not one.
std::string record_dataset_id(const Json& j) {
  return j.is_object() && j.contains("dataset_id") && j["dataset_id"].is_string()
             ? j["dataset_id"].get<std::string>()
             : std::string();
}

std::vector<fs::path> record_files(const fs::path& progress) {
  std::vector<fs::path> files;
  if (!fs::is_directory(progress)) return files;
  for (const auto& e : fs::directory_iterator(progress))
    if (e.is_regular_file() && e.path().extension() == ".json" && !is_atomic_temp_path(e.path()))
      files.push_back(e.path());
  return files;
}

Json read_record(const fs::path& p) {
  try {
    return read_json_file(p);
  } catch (const InputError&) {
    return Json();  // records are written atomically: not one of ours, the frame is not done
  }
}

}  // namespace

DatasetProgress::DatasetProgress(const fs::path& root, DatasetManifest header, bool overwrite)
    : root_(root), header_(std::move(header)) {
  header_.frames.clear();
  const fs::path progress = root_ / kProgressDir;
  const fs::path manifest_path = root_ / "dataset.json";
  const std::string& id = header_.dataset_id;
  const std::string advice = "; pass --overwrite to replace it or choose another --out";

  // What the folder holds now: this dataset (finished or not), another one, or no dataset.
  std::string foreign;  // the error if it is not this dataset
  std::string foreign_file;
  DatasetManifest existing;
  if (fs::exists(manifest_path)) {
    existing = read_dataset_manifest(root_);
    if (existing.dataset_id != id) {
      foreign = "the folder holds another dataset (" + existing.dataset_id +
                ", this config makes " + id + ")" + advice;
      foreign_file = manifest_path.string();
    }
  } else if (fs::is_directory(progress)) {
    for (const auto& p : record_files(progress)) {
      const std::string rid = record_dataset_id(read_record(p));
      if (!rid.empty() && rid != id) {
        foreign =
            "the folder holds an unfinished dataset " + rid + ", this config makes " + id + advice;
        foreign_file = p.string();
        break;
      }
    }
  } else if (fs::exists(root_) && !fs::is_empty(root_)) {
    foreign = "output folder exists and is not a csrd dataset" + advice;
    foreign_file = root_.string();
  }
  if (!foreign.empty()) {
    if (!overwrite)
      throw InputError(foreign_file, foreign_file == root_.string() ? "" : "dataset_id", foreign);
    remove_dataset(root_);
    existing = DatasetManifest{};
  }

  // The progress folder comes first: anything a run creates is inside a folder that
  // has it, so a killed run is always recognised as one.
  fs::create_directories(progress);
  lock_fd_ = ::open((progress / "lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0)
    throw InputError((progress / "lock").string(), "",
                     std::string("cannot create the lock file: ") + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw InputError(root_.string(), "",
                     "another csrd process is writing into this folder (one writer per folder; "
                     "use --shard with one folder per shard and csrd merge)");
  }
  removed_temp_files_ = remove_atomic_temp_files(root_);

  for (auto& f : existing.frames)
    if (files_present(root_, f)) done_[f.frame] = std::move(f);
  for (const auto& p : record_files(progress)) {
    const Json j = read_record(p);
    if (record_dataset_id(j) != id) continue;
    try {
      ManifestFrame f = manifest_frame_from_json(JsonView(j, p.string()));
      if (f.frame >= 0 && f.frame < header_.total_frames && files_present(root_, f))
        done_[f.frame] = std::move(f);
    } catch (const InputError&) {
      // not a record this csrd wrote: the frame is not done
    }
  }
}

DatasetProgress::~DatasetProgress() {
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

const ManifestFrame* DatasetProgress::done(int frame) const {
  auto it = done_.find(frame);
  return it == done_.end() ? nullptr : &it->second;
}

void DatasetProgress::record(const ManifestFrame& frame) {
  CSRD_CHECK(frame.frame >= 0 && frame.frame < header_.total_frames, "frame out of range");
  write_json_atomic(root_ / kProgressDir / (frame_stem(frame.frame) + ".json"),
                    record_json(header_.dataset_id, frame));
  std::lock_guard<std::mutex> lock(mutex_);
  done_[frame.frame] = frame;
}

DatasetManifest DatasetProgress::finish() {
  DatasetManifest m = header_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [frame, f] : done_) m.frames.push_back(f);
  }
  write_json_atomic(root_ / "dataset.json", to_json(m));
  std::error_code ec;
  fs::remove_all(root_ / kProgressDir, ec);
  if (ec)
    throw InputError(
        (root_ / kProgressDir).string(), "",
        "dataset.json is written but the progress folder cannot be removed: " + ec.message());
  return m;
}

std::pair<int, int> shard_frame_range(int index, int count, int total_frames) {
  CSRD_CHECK(count >= 1 && index >= 0 && index < count, "bad shard");
  const auto edge = [&](int i) {
    return static_cast<int>(static_cast<int64_t>(i) * total_frames / count);
  };
  return {edge(index), edge(index + 1)};
}

std::pair<int, int> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t used_i = 0, used_n = 0;
    const int i = std::stoi(text.substr(0, slash), &used_i);
    const int n = std::stoi(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1 || n < 1 || i < 0 || i >= n)
      throw std::invalid_argument("bad numbers");
    return {i, n};
  } catch (const std::exception&) {
    throw InputError("--shard", "",
                     "expected i/N with 0 <= i < N (shard i of N, 0-based), got '" + text + "'");
  }
}

}  // namespace csrd
