#include "core/json_io.h"

#include <unistd.h>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace csrd {

namespace {
std::string mib(size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

// A FIFO, device or socket would block or never end: csrd reads regular files only
// (symlinks followed). A missing file is left to the open, whose message says so.
void require_regular_file(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return;
  if (fs::is_directory(st)) throw InputError(path.string(), "", "expected a file, got a folder");
  if (fs::is_regular_file(st)) return;
  const char* kind = fs::is_fifo(st)             ? "a FIFO (named pipe)"
                     : fs::is_character_file(st) ? "a character device"
                     : fs::is_block_file(st)     ? "a block device"
                     : fs::is_socket(st)         ? "a socket"
                                                 : "not a regular file";
  throw InputError(path.string(), "",
                   std::string("is ") + kind + ": csrd reads regular files only");
}
}  // namespace

std::string read_file_bytes(const std::filesystem::path& path, size_t max_bytes) {
  std::error_code ec;
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open file for reading");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw InputError(path.string(), "",
                     "file is " + mib(size) + "; csrd reads files of this kind up to " +
                         mib(max_bytes) + " (split it, e.g. one file per frame)");
  // Read in chunks and re-check, for pipes and files that grow while being read.
  std::string out;
  std::vector<char> chunk(size_t{1} << 20);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    out.append(chunk.data(), static_cast<size_t>(in.gcount()));
    if (out.size() > max_bytes)
      throw InputError(
          path.string(), "",
          "file is larger than " + mib(max_bytes) + ", the limit for files of this kind");
  }
  if (in.bad()) throw InputError(path.string(), "", "read error");
  return out;
}

void check_json_depth(const std::string& text, const std::string& source_name, int max_depth) {
  int depth = 0, line = 1;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (c == '\\')
        ++i;  // skip the escaped character
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        throw InputError(source_name, "",
                         "JSON nests deeper than " + std::to_string(max_depth) +
                             " levels (at line " + std::to_string(line) +
                             "); no csrd file nests that deep");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

Json parse_json_text(const std::string& text, const std::string& source_name) {
  // No JSON text holds a raw NUL byte, and the parser would stop at one silently, accepting
  // a file padded or overwritten with zeros.
  if (const size_t nul = text.find('\0'); nul != std::string::npos)
    throw InputError(source_name, "",
                     "invalid JSON: NUL byte at offset " + std::to_string(nul) +
                         " (a file padded with zeros or not a text file)");
  check_json_depth(text, source_name);
  // A key given twice in one object is an error: JSON leaves its meaning open and
  // nlohmann would keep the last silently, so an edited file could change without a word.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const Json::parser_callback_t callback = [&](int, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
        keys.emplace_back();
        break;
      case Json::parse_event_t::object_end:
        keys.pop_back();
        break;
      case Json::parse_event_t::key:
        if (!keys.back().insert(parsed.get<std::string>()).second && duplicate.empty())
          duplicate = parsed.get<std::string>();
        break;
      default:
        break;
    }
    return true;
  };
  Json out;
  try {
    out = Json::parse(text, callback);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range on 1e999
    throw InputError(source_name, "", std::string("invalid JSON: ") + e.what());
  }
  if (!duplicate.empty())
    throw InputError(source_name, duplicate,
                     "the key appears twice in one object (which one is meant is undefined)");
  return out;
}

Json read_json_file(const std::filesystem::path& path, size_t max_bytes) {
  return parse_json_text(read_file_bytes(path, max_bytes), path.string());
}

void for_each_json_line(const std::filesystem::path& path,
                        const std::function<void(const std::string&, int)>& per_line,
                        size_t max_line_bytes) {
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open file for reading");
  std::string line;
  int line_no = 1;
  auto flush = [&] {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") != std::string::npos) per_line(line, line_no);
    line.clear();
  };
  std::vector<char> chunk(size_t{1} << 20);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const size_t n = static_cast<size_t>(in.gcount());
    size_t start = 0;
    for (size_t i = 0; i < n; ++i) {
      if (chunk[i] != '\n') continue;
      line.append(chunk.data() + start, i - start);
      if (line.size() > max_line_bytes) break;
      flush();
      ++line_no;
      start = i + 1;
    }
    if (line.size() <= max_line_bytes) line.append(chunk.data() + start, n - start);
    if (line.size() > max_line_bytes)
      throw InputError(path.string() + " line " + std::to_string(line_no), "",
                       "line is longer than " + mib(max_line_bytes) +
                           ", the limit for one JSON Lines record (is this a JSON Lines file?)");
  }
  if (in.bad()) throw InputError(path.string(), "", "read error");
  flush();
}

std::string dump_json(const Json& json) { return json.dump(1, ' ') + "\n"; }

void write_json_atomic(const std::filesystem::path& path, const Json& json) {
  write_file_atomic(path, dump_json(json));
}

bool JsonView::has(const std::string& key) const {
  return json_->is_object() && json_->contains(key);
}

void JsonView::fail(const std::string& message) const {
  throw InputError(file_, path_.empty() ? "/" : path_, message);
}

void JsonView::expect_object() const {
  if (!json_->is_object()) fail("expected an object, got " + std::string(json_->type_name()));
}

void JsonView::expect_array(size_t expected_size) const {
  if (!json_->is_array()) fail("expected an array, got " + std::string(json_->type_name()));
  if (expected_size && json_->size() != expected_size)
    fail("expected an array of " + std::to_string(expected_size) + " elements, got " +
         std::to_string(json_->size()));
}

JsonView JsonView::at(const std::string& key) const {
  expect_object();
  auto it = json_->find(key);
  if (it == json_->end()) {
    JsonView(*json_, file_, path_ + "/" + key).fail("required field is missing");
  }
  return JsonView(*it, file_, path_ + "/" + key);
}

JsonView JsonView::at(size_t index) const {
  expect_array();
  if (index >= json_->size()) fail("index " + std::to_string(index) + " out of range");
  return JsonView((*json_)[index], file_, path_ + "/" + std::to_string(index));
}

size_t JsonView::size() const {
  expect_array();
  return json_->size();
}

double JsonView::as_number() const {
  if (!json_->is_number()) fail("expected a number, got " + std::string(json_->type_name()));
  const double v = json_->get<double>();
  if (!std::isfinite(v)) fail("expected a finite number");
  return v;
}

int JsonView::as_int() const {
  if (!json_->is_number_integer())
    fail("expected an integer, got " +
         std::string(json_->is_number() ? "a fractional number" : json_->type_name()));
  const auto v = json_->get<int64_t>();
  if (v < INT32_MIN || v > INT32_MAX) fail("integer out of range");
  return static_cast<int>(v);
}

bool JsonView::as_bool() const {
  if (!json_->is_boolean()) fail("expected true or false, got " + std::string(json_->type_name()));
  return json_->get<bool>();
}

std::string JsonView::as_string() const {
  if (!json_->is_string()) fail("expected a string, got " + std::string(json_->type_name()));
  return json_->get<std::string>();
}

}  // namespace csrd
