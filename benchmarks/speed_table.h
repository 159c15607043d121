// The Markdown report of a csrd_speed JSON file (--benchmark_out_format=json): the
// machine and the frames first, then one table per stage (the benchmark name's prefix
// before '/'), with the time per iteration and every counter of each benchmark. When
// the run has repetitions, the median aggregate is shown.
#pragma once

#include <string>

#include "core/json_io.h"

namespace csrd::speed {

std::string speed_markdown(const Json& results, const std::string& source);

}  // namespace csrd::speed
