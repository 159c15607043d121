#include "core/output_paths.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <string>

#include "core/error.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

class OutputPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test and process: ctest runs the tests of this fixture in parallel.
    root_ = fs::temp_directory_path() /
            ("csrd_output_paths_test_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
             std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "D" / "frames");
    std::ofstream(root_ / "D" / "dataset.json") << "{}";
    std::ofstream(root_ / "D" / "frames" / "000000.json") << "{}";
    std::ofstream(root_ / "pred.json") << "{}";
    fs::create_directory_symlink(root_ / "D", root_ / "link_to_D");
  }
  void TearDown() override { fs::remove_all(root_); }

  // The message of the refusal, or "" when the output is accepted.
  std::string refusal(const OutputPath& out, const std::vector<InputPath>& inputs) {
    try {
      check_outputs_avoid_inputs({out}, inputs);
      return "";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), out.field);
      return e.what();
    }
  }
  InputPath dataset() const { return {root_ / "D", "--dataset", InputKind::kDataset}; }
  fs::path root_;
};

TEST_F(OutputPaths, AnOutputOverOrInsideAnInputIsRefused) {
  const std::string m = refusal({root_ / "D" / "frames" / "000000.json", "--out"}, {dataset()});
  EXPECT_NE(m.find("is inside the input dataset"), std::string::npos) << m;
  EXPECT_NE(m.find("--dataset"), std::string::npos) << m;
  EXPECT_NE(refusal({root_ / "D", "--out"}, {dataset()}).find("is the input dataset"),
            std::string::npos);
  EXPECT_NE(refusal({root_ / "pred.json", "--out"}, {{root_ / "pred.json", "--pred"}}), "");
  EXPECT_EQ(refusal({root_ / "elsewhere" / "out.json", "--out"}, {dataset()}), "");
  // A sibling whose name starts like the dataset's is not inside it.
  EXPECT_EQ(refusal({root_ / "D2" / "x.json", "--out"}, {dataset()}), "");
  // A trailing separator names the same folder.
  EXPECT_NE(refusal({(root_ / "D").string() + "/", "--out"}, {dataset()}).find("is the input"),
            std::string::npos);
  EXPECT_EQ(resolved_path((root_ / "D").string() + "/"), resolved_path(root_ / "D"));
}

TEST_F(OutputPaths, SymlinksAndDotDotSpellingsDoNotHideAnOverlap) {
  EXPECT_NE(refusal({root_ / "link_to_D" / "frames" / "x.jsonl", "--out"}, {dataset()}), "");
  EXPECT_NE(
      refusal({root_ / "D" / "frames" / ".." / "frames" / "new" / "x.jsonl", "--out"}, {dataset()}),
      "");
  EXPECT_NE(refusal({root_ / "elsewhere" / ".." / "D" / "dataset.json", "--out"}, {dataset()}), "");
}

TEST_F(OutputPaths, BesideADatasetMeansItsRootFolderOnlyAndNeverTheManifest) {
  OutputPath beside{root_ / "D" / "detections_pifpaf.jsonl", "--out", true};
  EXPECT_EQ(refusal(beside, {dataset()}), "");
  beside.path = root_ / "D" / "dataset.json";
  EXPECT_NE(refusal(beside, {dataset()}), "");
  beside.path = root_ / "D" / "frames" / "x.jsonl";
  EXPECT_NE(refusal(beside, {dataset()}), "");
  // Beside the dataset, but over another input.
  beside.path = root_ / "D" / "detections.jsonl";
  EXPECT_NE(refusal(beside, {dataset(), {root_ / "D" / "detections.jsonl", "--from"}}), "");
}

TEST_F(OutputPaths, AFolderWhoseContentsAreReplacedMayNotHoldAnInput) {
  OutputPath folder{root_, "--out", false, true};
  EXPECT_NE(refusal(folder, {dataset()}).find("holds the input dataset"), std::string::npos);
  folder.replaces_contents = false;
  EXPECT_EQ(refusal(folder, {dataset()}), "");
}

TEST_F(OutputPaths, EmptyPathsAreSkipped) {
  EXPECT_EQ(refusal({"", "--out"}, {dataset()}), "");
  EXPECT_EQ(refusal({root_ / "x", "--out"}, {{"", "--from"}}), "");
}

}  // namespace
}  // namespace csrd
