// Generated text inside hand-written documents: a block is
//   <!-- TAG ARGS -->
//   ...generated text...
//   <!-- end TAG -->
// and pasting replaces each block's body with render(ARGS). The leaderboards, the speed
// tables and the metric catalog are pasted into the READMEs this way, and their tests
// fail when a pasted body differs from what the command makes now.
#pragma once

#include <functional>
#include <string>

namespace csrd {

// `text` (the document `file`, named in errors) with every TAG block re-rendered. ARGS is
// the header's text between TAG and "-->", trimmed. An unterminated header or a missing
// end marker is an InputError naming the file.
std::string paste_generated_blocks(
    const std::string& text, const std::string& file, const std::string& tag,
    const std::function<std::string(const std::string& args)>& render);

}  // namespace csrd
