// The Markdown report of a csrd_speed JSON file (--benchmark_out_format=json): the
// machine and the frames first, then one table per stage (the benchmark name's prefix
// before '/'), with the time per iteration and every counter of each benchmark. When
// the run has repetitions, the median aggregate is shown.
//
// Documents carry the tables of a committed run between
//   <!-- csrd_speed --markdown PATH -->  and  <!-- end csrd_speed -->
// (PATH relative to the document's folder); `csrd_speed --paste-into DOC` re-pastes
// them, `csrd_speed --check DOC` fails when they are stale.
#pragma once

#include <functional>
#include <string>

#include "core/json_io.h"

namespace csrd::speed {

// run_state: also the load average and the date of the run (terminal output; documents
// leave them out so that they say what holds of the code, not of one afternoon).
std::string speed_markdown(const Json& results, const std::string& source, bool run_state = true);

// `text` (the document `file`) with every csrd_speed block re-pasted from load(PATH).
std::string paste_speed_tables(const std::string& text, const std::string& file,
                               const std::function<Json(const std::string&)>& load);

}  // namespace csrd::speed
