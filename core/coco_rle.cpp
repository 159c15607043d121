#include "core/coco_rle.h"

#include "core/error.h"

namespace csrd {

std::map<uint32_t, std::vector<uint32_t>> coco_rle_counts_by_label(
    const std::vector<uint16_t>& labels, int width, int height) {
  CSRD_CHECK(labels.size() == size_t(width) * size_t(height), "label image size");
  // Per label: its counts so far and the column-major index where its last run of 1s ended.
  struct State {
    std::vector<uint32_t> counts;
    uint64_t end = 0;
  };
  std::map<uint32_t, State> states;
  const uint64_t total = uint64_t(width) * uint64_t(height);
  for (int x = 0; x < width; ++x)
    for (int y = 0; y < height; ++y) {
      const uint16_t label = labels[size_t(y) * size_t(width) + size_t(x)];
      if (label == 0) continue;
      const uint64_t index = uint64_t(x) * uint64_t(height) + uint64_t(y);
      State& s = states[label];
      if (!s.counts.empty() && s.end == index) {
        ++s.counts.back();  // the run of 1s goes on
      } else {
        s.counts.push_back(static_cast<uint32_t>(index - s.end));  // 0s (the first may be 0)
        s.counts.push_back(1);
      }
      s.end = index + 1;
    }
  std::map<uint32_t, std::vector<uint32_t>> out;
  for (auto& [label, s] : states) {
    if (s.end < total) s.counts.push_back(static_cast<uint32_t>(total - s.end));
    out[label] = std::move(s.counts);
  }
  return out;
}

std::string coco_rle_string(const std::vector<uint32_t>& counts) {
  std::string out;
  for (size_t i = 0; i < counts.size(); ++i) {
    int64_t x = counts[i];
    if (i > 2) x -= counts[i - 2];
    bool more = true;
    while (more) {
      char c = static_cast<char>(x & 0x1f);
      x >>= 5;  // arithmetic: negative differences keep their sign
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      out.push_back(static_cast<char>(c + 48));
    }
  }
  return out;
}

std::vector<uint32_t> coco_rle_counts_from_string(const std::string& text, const std::string& file,
                                                  const std::string& field) {
  std::vector<uint32_t> counts;
  size_t p = 0;
  while (p < text.size()) {
    int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= text.size()) throw InputError(file, field, "RLE string ends inside a count");
      const int c = static_cast<unsigned char>(text[p]) - 48;
      if (c < 0 || c > 63) throw InputError(file, field, "RLE string has a character out of range");
      if (k > 12) throw InputError(file, field, "RLE count too long");
      x |= int64_t(c & 0x1f) << (5 * k);
      more = c & 0x20;
      ++p, ++k;
      if (!more && (c & 0x10)) x |= -(int64_t(1) << (5 * k));  // sign-extend
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    if (x < 0 || x > int64_t(UINT32_MAX)) throw InputError(file, field, "RLE count out of range");
    counts.push_back(static_cast<uint32_t>(x));
  }
  return counts;
}

}  // namespace csrd
