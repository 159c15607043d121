// Generated blocks: only the bodies between a tag's markers change, and broken markers
// are refused naming the document.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"
#include "core/generated_blocks.h"

namespace csrd {
namespace {

TEST(GeneratedBlocks, ReplacesOnlyTheBodiesOfTheTag) {
  const std::string doc =
      "intro\n<!-- t --a 1   -->\nold body\n<!-- end t -->\nmiddle\n"
      "<!-- tx -->\nnot ours\n<!-- end tx -->\n<!-- t -->\n<!-- end t -->\ntail\n";
  std::vector<std::string> seen;
  const auto render = [&](const std::string& args) {
    seen.push_back(args);
    return "[" + args + "]\n";
  };
  const std::string pasted = paste_generated_blocks(doc, "doc.md", "t", render);
  EXPECT_EQ(pasted,
            "intro\n<!-- t --a 1   -->\n[--a 1]\n<!-- end t -->\nmiddle\n"
            "<!-- tx -->\nnot ours\n<!-- end tx -->\n<!-- t -->\n[]\n<!-- end t -->\ntail\n");
  EXPECT_EQ(seen, (std::vector<std::string>{"--a 1", ""}));
  EXPECT_EQ(paste_generated_blocks(pasted, "doc.md", "t", render), pasted);  // a fixed point
  EXPECT_EQ(paste_generated_blocks("no blocks\n", "doc.md", "t", render), "no blocks\n");
}

TEST(GeneratedBlocks, BrokenMarkersNameTheDocument) {
  const auto render = [](const std::string&) { return std::string("x\n"); };
  for (const std::string doc :
       {"<!-- t -->\nbody without an end\n", "<!-- t no header end\n", "<!-- t -->"}) {
    try {
      paste_generated_blocks(doc, "notes/doc.md", "t", render);
      FAIL() << "accepted: " << doc;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("notes/doc.md"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace csrd
