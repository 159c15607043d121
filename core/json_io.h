// Reading and writing JSON files with errors that name the file and the JSON path.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "core/atomic_file.h"

namespace csrd {

using Json = nlohmann::ordered_json;

// Limits on user JSON, so a hostile or broken file gets a clear error instead of
// exhausting memory or the stack (nlohmann parses iteratively, but copying, comparing
// and dumping a document recurse, and so does tinygltf's extras reader). Every csrd
// format nests fewer than 10 levels; the largest files (predictions of 100k frames)
// are a few hundred MB.
constexpr int kMaxJsonDepth = 64;
constexpr size_t kMaxJsonFileBytes = size_t{1} << 30;   // 1 GiB
constexpr size_t kMaxJsonLineBytes = size_t{64} << 20;  // 64 MiB per JSON Lines record

// Throws InputError(source_name, "", ...) naming the line when arrays/objects nest
// deeper than max_depth (strings are skipped, so brackets inside them do not count).
void check_json_depth(const std::string& text, const std::string& source_name,
                      int max_depth = kMaxJsonDepth);
constexpr size_t kMaxConfigFileBytes = size_t{16} << 20;  // scene configs and presets: 16 MiB

Json read_json_file(const std::filesystem::path& path, size_t max_bytes = kMaxJsonFileBytes);
// Depth-checked parse; `source_name` names the file (and line) in errors.
Json parse_json_text(const std::string& text, const std::string& source_name);
// Calls per_line(text, line_number) for every non-blank line of a JSON Lines file,
// reading in chunks so a file without newlines cannot exhaust memory.
void for_each_json_line(const std::filesystem::path& path,
                        const std::function<void(const std::string&, int)>& per_line,
                        size_t max_line_bytes = kMaxJsonLineBytes);

// Atomic (core/atomic_file.h): a reader never sees a partly written file.
void write_json_atomic(const std::filesystem::path& path, const Json& json);
std::string dump_json(const Json& json);  // the byte format every csrd JSON file uses
// The whole file; an InputError when it is larger than max_bytes (checked before reading).
std::string read_file_bytes(const std::filesystem::path& path,
                            size_t max_bytes = std::numeric_limits<size_t>::max());

// Typed access to a field of an object; errors say file, JSON path and what was expected.
class JsonView {
 public:
  JsonView(const Json& json, std::string file, std::string path = "")
      : json_(&json), file_(std::move(file)), path_(std::move(path)) {}

  const Json& json() const { return *json_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }

  bool has(const std::string& key) const;
  JsonView at(const std::string& key) const;  // required field
  JsonView at(size_t index) const;            // array element
  size_t size() const;                        // array length (errors if not an array)

  double as_number() const;  // finite numbers only
  int as_int() const;
  bool as_bool() const;
  std::string as_string() const;
  void expect_object() const;
  void expect_array(size_t expected_size = 0) const;  // 0 = any length

  [[noreturn]] void fail(const std::string& message) const;

 private:
  const Json* json_;
  std::string file_;
  std::string path_;
};

}  // namespace csrd
