// The one split type: the names it accepts, what it refuses (naming where the name came
// from), and which frames it selects.
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/split.h"

namespace csrd {
namespace {

TEST(Split, AcceptsAllTrainTestAndSelectsTheirFrames) {
  EXPECT_TRUE(Split().is_all());
  EXPECT_EQ(Split::all().name(), "all");
  EXPECT_TRUE(Split("all").contains("train") && Split("all").contains("test"));
  EXPECT_TRUE(Split("test").contains("test"));
  EXPECT_FALSE(Split("test").contains("train"));
  EXPECT_FALSE(Split("train").is_all());
  EXPECT_EQ(Split("train"), Split::parse("train", "f.json", "/split"));
  EXPECT_NE(Split("train"), Split::all());
}

TEST(Split, OtherNamesAreInputErrorsNamingTheirSource) {
  for (const char* bad : {"", "val", "Test", "all ", "*"}) {
    try {
      Split s(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "command line");
      EXPECT_EQ(e.field(), "--split");
      EXPECT_NE(std::string(e.what()).find("expected all, train or test"), std::string::npos);
    }
  }
  try {
    Split::parse("validation", "baseline.json", "/benchmark/split");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "baseline.json");
    EXPECT_EQ(e.field(), "/benchmark/split");
  }
}

}  // namespace
}  // namespace csrd
