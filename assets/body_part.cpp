#include "assets/body_part.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <string>
#include <utility>
#include <vector>

namespace csrd {

std::string_view body_part_name(BodyPart part) {
  static constexpr std::array<std::string_view, kNumBodyParts> names = {
      "skin", "hair", "upper", "lower", "shoes", "eyes", "hat", "bag", "trim", "other"};
  return names[static_cast<int>(part)];
}

BodyPart body_part_from_name(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // Order matters: "skinny_jeans" is trousers, "eyelashes" are eyes, "hat_hair" a hat.
  static const std::vector<std::pair<BodyPart, std::vector<std::string>>> rules = {
      {BodyPart::kHat, {"hat", "cap", "helmet"}},
      {BodyPart::kBag, {"bag", "backpack"}},
      {BodyPart::kTrim, {"trim", "collar", "placket", "zip", "button"}},
      {BodyPart::kHair, {"hair", "brow"}},
      {BodyPart::kEyes, {"eye"}},
      {BodyPart::kShoes, {"shoe", "boot", "sneaker"}},
      {BodyPart::kLower, {"lower", "pants", "trouser", "skirt", "jean", "shorts", "leg"}},
      {BodyPart::kUpper, {"upper", "shirt", "top", "jacket", "coat", "sweater", "hoodie"}},
      {BodyPart::kSkin, {"skin", "body", "face"}},
  };
  for (const auto& [part, keys] : rules) {
    for (const auto& key : keys) {
      if (lower.find(key) != std::string::npos) return part;
    }
  }
  return BodyPart::kOther;
}

}  // namespace csrd
