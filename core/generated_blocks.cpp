#include "core/generated_blocks.h"

#include "core/error.h"

namespace csrd {

std::string paste_generated_blocks(
    const std::string& text, const std::string& file, const std::string& tag,
    const std::function<std::string(const std::string& args)>& render) {
  const std::string open = "<!-- " + tag + " ", close = "<!-- end " + tag + " -->";
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t start = text.find(open, pos);
    if (start == std::string::npos) break;
    const size_t header_end = text.find("-->", start + open.size() - 1);
    const size_t line_end =
        header_end == std::string::npos ? header_end : text.find('\n', header_end);
    if (line_end == std::string::npos)
      throw InputError(file, "<!-- " + tag + " -->", "unterminated block header");
    const size_t end = text.find(close, line_end);
    if (end == std::string::npos)
      throw InputError(file, "<!-- " + tag + " -->", "no '" + close + "' after the block header");
    std::string args = text.substr(start + open.size(), header_end - start - open.size());
    while (!args.empty() && args.back() == ' ') args.pop_back();
    out += text.substr(pos, line_end + 1 - pos);
    out += render(args);
    pos = end;
  }
  out += text.substr(pos);
  return out;
}

}  // namespace csrd
