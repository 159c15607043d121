// Which garment or body region a surface of a human asset is, so an identity's
// appearance can colour it. Parts come from material / mesh / node names.
#pragma once

#include <string_view>

namespace csrd {

enum class BodyPart : int {
  kSkin = 0,
  kHair,
  kUpper,  // shirt / jacket: torso and upper arms
  kLower,  // trousers / skirt: hips and legs
  kShoes,
  kEyes,
  kHat,    // optional accessory, toggled per identity
  kBag,    // optional accessory (backpack), toggled per identity
  kTrim,   // the front of a garment (placket, zip, open jacket's shirt), toggled per identity
  kOther,  // keeps the asset's own base colour
};
constexpr int kNumBodyParts = 10;

std::string_view body_part_name(BodyPart part);
// Case-insensitive keyword match: hat, bag|backpack, trim|collar|placket|zip|button, hair,
// eye, shoe|boot|sneaker,
// lower|pants|trousers|skirt|jeans|shorts, upper|shirt|top|jacket|coat|sweater|hoodie,
// skin|body|face; anything else is kOther. Accessories are tested first so "hat_hair"
// is a hat.
BodyPart body_part_from_name(std::string_view name);
inline bool is_accessory(BodyPart part) { return part == BodyPart::kHat || part == BodyPart::kBag; }

}  // namespace csrd
