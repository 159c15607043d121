// Readers accept regular files only: a FIFO, a device or a folder is an InputError at once,
// never a hang or an endless read.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/json_io.h"
#include "core/safe_name.h"

namespace csrd {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(InputFiles, FifosDevicesAndFoldersAreRefusedAtOnce) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("csrd_input_files_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path fifo = dir / "scene.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // With no writer, opening the FIFO would block forever; the check comes first.
  std::string e = error_of([&] { read_json_file(fifo); });
  EXPECT_NE(e.find("FIFO"), std::string::npos) << e;
  EXPECT_NE(e.find(fifo.string()), std::string::npos) << e;
  e = error_of([&] { for_each_json_line(fifo, [](const std::string&, int) {}); });
  EXPECT_NE(e.find("FIFO"), std::string::npos) << e;
  e = error_of([&] { read_file_bytes("/dev/zero"); });
  EXPECT_NE(e.find("character device"), std::string::npos) << e;
  e = error_of([&] { read_file_bytes(dir); });
  EXPECT_NE(e.find("expected a file, got a folder"), std::string::npos) << e;
  // A symlink to a regular file is read.
  std::ofstream(dir / "real.json") << R"({"a": 1})";
  fs::create_symlink(dir / "real.json", dir / "link.json");
  EXPECT_EQ(read_json_file(dir / "link.json")["a"], 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace csrd

namespace csrd {
namespace {

TEST(SafeName, NamesThatCouldLeaveTheirFolderAreRefused) {
  for (const char* ok : {"csrd2", "csrd5-sparse", "my_method+v2", "a.b"})
    EXPECT_EQ(unsafe_name_reason(ok), "") << ok;
  for (const char* bad : {"", "..", "../x", "a/b", ".hidden", "-rf", "a b", "a\\b", "name\n"})
    EXPECT_NE(unsafe_name_reason(bad), "") << bad;
  EXPECT_NE(unsafe_name_reason(std::string(65, 'a')), "");
  EXPECT_THROW(check_safe_name("../../x", "command line", "--pred"), InputError);
}

}  // namespace
}  // namespace csrd

#include "core/coco_rle.h"

namespace csrd {
namespace {

// Hand-checked against pycocotools' rleToString: "054" is counts (0, 5, 4); "234N" is
// (2, 3, 4, 1), whose last count is stored as 1 - 3 = -2.
TEST(CocoRle, StringsMatchCocosEncodingAndRoundTrip) {
  EXPECT_EQ(coco_rle_string({0, 5, 4}), "054");
  EXPECT_EQ(coco_rle_string({2, 3, 4, 1}), "234N");
  EXPECT_EQ(coco_rle_counts_from_string("234N", "f", "counts"),
            (std::vector<uint32_t>{2, 3, 4, 1}));
  const std::vector<uint32_t> big = {0, 70000, 5, 1, 123456, 7, 250000};
  EXPECT_EQ(coco_rle_counts_from_string(coco_rle_string(big), "f", "counts"), big);
  EXPECT_THROW(coco_rle_counts_from_string("0\x7f", "f", "counts"), InputError);
  // A 3 x 2 label image (row-major): label 1 at (x 0, y 0..1), label 2 at (x 2, y 1).
  const std::vector<uint16_t> labels = {1, 0, 0, 1, 0, 2};
  const auto by = coco_rle_counts_by_label(labels, 3, 2);
  EXPECT_EQ(by.at(1), (std::vector<uint32_t>{0, 2, 4}));  // column-major: 1 1 | 0 0 | 0 0
  EXPECT_EQ(by.at(2), (std::vector<uint32_t>{5, 1}));     // 0 0 0 0 0 | 1
}

}  // namespace
}  // namespace csrd

namespace csrd {
namespace {

TEST(JsonText, ADuplicateKeyIsAnErrorButTheSameKeyInAnotherObjectIsNot) {
  EXPECT_THROW(parse_json_text(R"({"views": 2, "views": 3})", "f.json"), InputError);
  EXPECT_THROW(parse_json_text(R"({"a": {"b": 1, "b": 1}})", "f.json"), InputError);
  const Json ok =
      parse_json_text(R"({"a": {"b": 1}, "c": {"b": 2}, "d": [{"b": 3}, {"b": 4}]})", "f.json");
  EXPECT_EQ(ok["c"]["b"], 2);
  EXPECT_EQ(ok["d"][1]["b"], 4);
}

}  // namespace
}  // namespace csrd
