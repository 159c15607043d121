#include "core/json_io.h"

#include <unistd.h>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace csrd {

std::string read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Json parse_json_text(const std::string& text, const std::string& source_name) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(source_name, "", std::string("invalid JSON: ") + e.what());
  }
}

Json read_json_file(const std::filesystem::path& path) {
  return parse_json_text(read_file_bytes(path), path.string());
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
