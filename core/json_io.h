// Reading and writing JSON files with errors that name the file and the JSON path.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/atomic_file.h"

namespace csrd {

using Json = nlohmann::ordered_json;

Json read_json_file(const std::filesystem::path& path);
Json parse_json_text(const std::string& text, const std::string& source_name);

// Atomic (core/atomic_file.h): a reader never sees a partly written file.
void write_json_atomic(const std::filesystem::path& path, const Json& json);
std::string dump_json(const Json& json);  // the byte format every csrd JSON file uses
std::string read_file_bytes(const std::filesystem::path& path);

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
