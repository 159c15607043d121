// A leaderboard file (eval/leaderboards/*.json or --board FILE).
#include "eval/leaderboard.h"
#include "fuzz/fuzz_target.h"

void fuzz_one(const std::string& text) {
  csrd::leaderboard_from_json(csrd::parse_json_text(text, "board.json"), "board.json");
}
