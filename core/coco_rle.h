// COCO run-length encoding of binary masks (the `segmentation` of an annotation): counts of
// alternating runs of 0s and 1s over the pixels in column-major order (x outer, y inner),
// starting with 0s and covering every pixel; and COCO's compact string form of the counts
// (the one pycocotools' `encode` writes: 5-bit groups, each count after the second stored as
// the difference to the count two before, 48 added to each character).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace csrd {

// The RLE counts of every nonzero label of a width x height label image (row-major, as
// images are stored), by label: one pass over the image.
std::map<uint32_t, std::vector<uint32_t>> coco_rle_counts_by_label(
    const std::vector<uint16_t>& labels, int width, int height);

std::string coco_rle_string(const std::vector<uint32_t>& counts);
// InputError(file, field, ...) on a malformed string.
std::vector<uint32_t> coco_rle_counts_from_string(const std::string& text, const std::string& file,
                                                  const std::string& field);

}  // namespace csrd
