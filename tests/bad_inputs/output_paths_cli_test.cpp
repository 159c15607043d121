// csrd's own commands never write over what they read: each case points an output option
// at a dataset file, a folder inside the dataset, the dataset itself (even with
// --overwrite), an input file, or one of those through a symlink; the command must exit 2
// naming the option and leave every dataset file as it was.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/json_io.h"
#include "tests/generator/small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string err;
};

CliRun csrd(const std::vector<std::string>& args, const fs::path& scratch) {
  std::string cmd = std::string("'") + CSRD_BINARY + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " >/dev/null 2>'" + (scratch / "stderr.txt").string() + "'";
  const int status = std::system(cmd.c_str());
  CliRun r;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  r.err = read_file_bytes(scratch / "stderr.txt");
  return r;
}

TEST(OutputPathsCli, NoCommandWritesOverItsInputs) {
  const fs::path t = fs::temp_directory_path() / "csrd_output_paths_cli";
  fs::remove_all(t);
  fs::create_directories(t);
  const std::string d = (t / "D").string();
  ASSERT_EQ(csrd({"generate", "--preset", "csrd2", "--frames", "2", "--no-images", "--out", d}, t)
                .exit_code,
            0);
  // The documented default: detections beside the dataset.
  ASSERT_EQ(csrd({"detect", "--dataset", d}, t).exit_code, 0);
  const std::string dets = d + "/detections_pifpaf.jsonl";
  fs::create_directory_symlink(t / "D", t / "link");
  const auto before = testing::tree_bytes(t / "D");
  std::string frame;  // any frame annotation
  for (const auto& [rel, bytes] : before)
    if (rel.rfind("frames/", 0) == 0) frame = d + "/" + rel;
  ASSERT_FALSE(frame.empty());

  struct Case {
    std::vector<std::string> args;
    std::string field, expect;
  };
  const std::vector<Case> cases = {
      {{"detect", "--dataset", d, "--out", frame}, "--out", "is inside the input dataset"},
      {{"detect", "--dataset", d, "--out", d + "/dataset.json"}, "--out", "inside"},
      {{"detect", "--dataset", d, "--out", (t / "link" / "frames" / "x.jsonl").string()},
       "--out",
       "inside"},
      {{"detect", "--dataset", d, "--from", dets, "--out", dets}, "--out", "is the input file"},
      {{"export", "--dataset", d, "--format", "coco", "--out", d, "--overwrite"},
       "--out",
       "is the input dataset"},
      {{"export", "--dataset", d, "--format", "coco", "--out", d + "/coco"}, "--out", "inside"},
      {{"export", "--dataset", d, "--format", "csrd", "--out", t.string(), "--overwrite"},
       "--out",
       "holds the input dataset"},
      {{"register", "--dataset", d, "--detections", dets, "--out", dets, "--no-images"},
       "--out",
       "is the input file"},
      {{"register", "--dataset", d, "--detections", dets, "--out", d + "/frames/p.json",
        "--no-images"},
       "--out",
       "inside"},
      {{"eval", "--dataset", d, "--detections", dets, "--pred", (t / "p.json").string(), "--out",
        d + "/ids"},
       "--out",
       "inside"},
      {{"stats", d, "--detections", dets, "--json", frame}, "--json", "inside"},
      {{"train", "--dataset", d, "--detections", dets, "--out", dets}, "--out", "the input"},
      {{"merge", d + "/merged", d}, "OUT", "inside"},
  };
  for (const Case& c : cases) {
    std::string line;
    for (const auto& a : c.args) line += a + " ";
    const CliRun r = csrd(c.args, t);
    EXPECT_EQ(r.exit_code, 2) << line << "\n" << r.err;
    EXPECT_NE(r.err.find(c.field), std::string::npos) << line << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << line << "\n" << r.err;
  }
  EXPECT_EQ(testing::tree_bytes(t / "D"), before) << "a refused command changed the dataset";
  EXPECT_FALSE(fs::exists(t / "D" / "coco"));
  EXPECT_EQ(csrd({"verify", d}, t).exit_code, 0);
  fs::remove_all(t);
}

}  // namespace
}  // namespace csrd
