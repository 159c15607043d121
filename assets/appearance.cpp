#include "assets/appearance.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"

namespace csrd {

namespace {

// Sub-streams of one identity, so changing how one attribute is drawn does not
// reshuffle the others.
enum IdentitySubStream : uint64_t {
  kBodySub = 1,
  kSkinHairSub,
  kUpperSub,
  kLowerSub,
  kShoesSub,
  kAccessorySub,
  kLookalikeSub,
  kTrimSub,
};

struct Swatch {
  float r, g, b;  // sRGB
  double weight;
};

const Swatch& pick(Rng& rng, const std::vector<Swatch>& palette) {
  double total = 0;
  for (const auto& s : palette) total += s.weight;
  double u = rng.uniform() * total;
  for (const auto& s : palette) {
    if (u < s.weight) return s;
    u -= s.weight;
  }
  return palette.back();
}

// A garment colour varies a little within its swatch (fading, dye lots).
Eigen::Vector3f jittered(Rng& rng, const Swatch& s, double brightness = 0.12, double tint = 0.04) {
  const double k = rng.uniform(1.0 - brightness, 1.0 + brightness);
  const double r = s.r * k * rng.uniform(1.0 - tint, 1.0 + tint);
  const double g = s.g * k * rng.uniform(1.0 - tint, 1.0 + tint);
  const double b = s.b * k * rng.uniform(1.0 - tint, 1.0 + tint);
  return srgb_to_linear(static_cast<float>(std::clamp(r, 0.0, 1.0)),
                        static_cast<float>(std::clamp(g, 0.0, 1.0)),
                        static_cast<float>(std::clamp(b, 0.0, 1.0)));
}

Material solid(const Eigen::Vector3f& albedo) {
  Material m;
  m.albedo = albedo;
  m.albedo2 = albedo;
  m.pattern = Pattern::kSolid;
  m.pattern_scale = 1.0f;
  return m;
}

// Street clothing: mostly dark, grey, navy, blue and white; bright colours are rare.
const std::vector<Swatch>& upper_palette() {
  static const std::vector<Swatch> p = {
      {0.06f, 0.06f, 0.07f, 16}, {0.22f, 0.22f, 0.23f, 10}, {0.50f, 0.50f, 0.50f, 7},
      {0.90f, 0.90f, 0.88f, 10}, {0.10f, 0.13f, 0.28f, 10}, {0.20f, 0.35f, 0.60f, 7},
      {0.55f, 0.68f, 0.85f, 5},  {0.78f, 0.70f, 0.55f, 5},  {0.40f, 0.28f, 0.18f, 5},
      {0.35f, 0.37f, 0.20f, 4},  {0.10f, 0.25f, 0.15f, 3},  {0.40f, 0.08f, 0.12f, 4},
      {0.75f, 0.12f, 0.12f, 4},  {0.90f, 0.75f, 0.15f, 2},  {0.90f, 0.60f, 0.70f, 3},
      {0.90f, 0.45f, 0.10f, 2},  {0.40f, 0.20f, 0.50f, 2},  {0.15f, 0.45f, 0.45f, 2},
  };
  return p;
}
const std::vector<Swatch>& denim_palette() {
  static const std::vector<Swatch> p = {{0.10f, 0.15f, 0.30f, 4},
                                        {0.22f, 0.32f, 0.52f, 4},
                                        {0.42f, 0.52f, 0.68f, 2},
                                        {0.08f, 0.08f, 0.10f, 2}};
  return p;
}
const std::vector<Swatch>& lower_palette() {
  static const std::vector<Swatch> p = {
      {0.06f, 0.06f, 0.07f, 24}, {0.22f, 0.22f, 0.23f, 12}, {0.48f, 0.48f, 0.48f, 6},
      {0.10f, 0.12f, 0.25f, 10}, {0.70f, 0.62f, 0.45f, 10}, {0.38f, 0.27f, 0.17f, 5},
      {0.33f, 0.35f, 0.22f, 5},  {0.88f, 0.88f, 0.85f, 2},  {0.55f, 0.12f, 0.12f, 1},
      {0.25f, 0.40f, 0.55f, 2},
  };
  return p;
}
const std::vector<Swatch>& shoe_palette() {
  static const std::vector<Swatch> p = {
      {0.05f, 0.05f, 0.05f, 35}, {0.92f, 0.92f, 0.90f, 28}, {0.25f, 0.25f, 0.26f, 10},
      {0.30f, 0.18f, 0.10f, 12}, {0.55f, 0.55f, 0.55f, 7},  {0.12f, 0.14f, 0.30f, 4},
      {0.70f, 0.15f, 0.12f, 2},  {0.75f, 0.65f, 0.45f, 2},
  };
  return p;
}
const std::vector<Swatch>& hat_palette() {
  static const std::vector<Swatch> p = {
      {0.06f, 0.06f, 0.07f, 30}, {0.12f, 0.14f, 0.30f, 15}, {0.45f, 0.45f, 0.46f, 12},
      {0.85f, 0.85f, 0.82f, 12}, {0.72f, 0.62f, 0.45f, 10}, {0.70f, 0.12f, 0.12f, 8},
      {0.30f, 0.35f, 0.20f, 7},  {0.20f, 0.40f, 0.70f, 6},
  };
  return p;
}
const std::vector<Swatch>& bag_palette() {
  static const std::vector<Swatch> p = {
      {0.05f, 0.05f, 0.06f, 45}, {0.25f, 0.25f, 0.27f, 15}, {0.12f, 0.14f, 0.30f, 12},
      {0.35f, 0.24f, 0.15f, 10}, {0.33f, 0.36f, 0.22f, 8},  {0.65f, 0.15f, 0.12f, 5},
      {0.20f, 0.40f, 0.65f, 5},
  };
  return p;
}
const std::vector<Swatch>& hair_palette(bool dark_skin) {
  static const std::vector<Swatch> p = {
      {0.05f, 0.04f, 0.04f, 35}, {0.17f, 0.11f, 0.07f, 28}, {0.35f, 0.23f, 0.14f, 14},
      {0.74f, 0.61f, 0.40f, 10}, {0.50f, 0.22f, 0.10f, 5},  {0.62f, 0.62f, 0.60f, 8},
  };
  static const std::vector<Swatch> dark = {
      {0.04f, 0.035f, 0.035f, 80}, {0.15f, 0.10f, 0.07f, 12}, {0.55f, 0.55f, 0.53f, 8}};
  return dark_skin ? dark : p;
}
const std::vector<Swatch>& eye_palette() {
  static const std::vector<Swatch> p = {
      {0.16f, 0.09f, 0.05f, 70}, {0.30f, 0.40f, 0.50f, 15}, {0.32f, 0.30f, 0.15f, 15}};
  return p;
}

// Skin tones from light to dark (sRGB); a tone is a position along this ramp.
Eigen::Vector3f skin_tone(double t) {
  static const std::vector<Eigen::Vector3f> ramp = {{0.98f, 0.84f, 0.74f}, {0.93f, 0.75f, 0.62f},
                                                    {0.82f, 0.62f, 0.47f}, {0.65f, 0.46f, 0.32f},
                                                    {0.47f, 0.31f, 0.21f}, {0.30f, 0.19f, 0.13f}};
  const double x = std::clamp(t, 0.0, 1.0) * (ramp.size() - 1);
  const int i = std::min(static_cast<int>(x), static_cast<int>(ramp.size()) - 2);
  const float f = static_cast<float>(x - i);
  return ramp[i] * (1.0f - f) + ramp[i + 1] * f;
}

// A garment: a swatch, and sometimes a pattern mixing in a second colour.
Material garment(Rng& rng, const std::vector<Swatch>& palette, double stripes, double checks) {
  Material m = solid(jittered(rng, pick(rng, palette)));
  const double u = rng.uniform();
  if (u < stripes) {
    m.pattern = Pattern::kStripes;
    m.albedo2 = rng.bernoulli(0.5) ? jittered(rng, {0.9f, 0.9f, 0.88f, 1})
                                   : jittered(rng, pick(rng, palette));
    m.pattern_scale = static_cast<float>(rng.uniform(5.0, 14.0));  // stripes per meter
  } else if (u < stripes + checks) {
    m.pattern = Pattern::kChecks;
    m.albedo2 = jittered(rng, pick(rng, palette));
    m.pattern_scale = static_cast<float>(rng.uniform(4.0, 10.0));
  }
  return m;
}

Material denim(Rng& rng) {
  Material m = solid(jittered(rng, pick(rng, denim_palette()), 0.1, 0.03));
  m.pattern = Pattern::kDenim;
  m.albedo2 = m.albedo * static_cast<float>(rng.uniform(1.25, 1.6));
  m.albedo2 = m.albedo2.cwiseMin(1.0f);
  m.pattern_scale = static_cast<float>(rng.uniform(30.0, 50.0));
  return m;
}

// Copies a colour with a tiny perturbation (look-alikes are not identical twins).
Material perturbed(Rng& rng, Material m) {
  for (int c = 0; c < 3; ++c) {
    m.albedo[c] = std::clamp(m.albedo[c] * static_cast<float>(rng.uniform(0.97, 1.03)), 0.0f, 1.0f);
    m.albedo2[c] =
        std::clamp(m.albedo2[c] * static_cast<float>(rng.uniform(0.97, 1.03)), 0.0f, 1.0f);
  }
  return m;
}

// The front panel of a shirt: mostly a contrast (a white shirt under a dark jacket, a dark
// zip on a light top), else another street colour or a shade of the garment itself.
Material front_trim(Rng& rng, const Material& upper) {
  const Eigen::Vector3f& c = upper.albedo;
  const float luminance = 0.2126f * c.x() + 0.7152f * c.y() + 0.0722f * c.z();
  const double u = rng.uniform();
  if (u < 0.5) {
    return luminance < 0.12f ? solid(jittered(rng, {0.88f, 0.87f, 0.84f, 1}, 0.08, 0.02))
                             : solid(jittered(rng, {0.1f, 0.1f, 0.11f, 1}, 0.15, 0.03));
  }
  if (u < 0.8) return solid(jittered(rng, pick(rng, upper_palette())));
  const float k = luminance > 0.05f ? 0.45f : 3.0f;
  return solid((c * k).cwiseMin(1.0f));
}

}  // namespace

Eigen::Vector3f srgb_to_linear(float r, float g, float b) {
  auto f = [](float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
  };
  return Eigen::Vector3f(f(r), f(g), f(b));
}

AppearanceModel::AppearanceModel(const AppearanceConfig& config) : config_(config) {
  if (config_.num_identities < 1) {
    throw InputError("", "num_identities", "must be at least 1");
  }
  if (!(config_.lookalike_share >= 0.0 && config_.lookalike_share <= 1.0)) {
    throw InputError("", "lookalike_share", "must be in [0, 1]");
  }
  if (config_.num_base_models < 1) throw InputError("", "num_base_models", "must be at least 1");
  if (config_.train_identities < 0 || config_.train_identities >= config_.num_identities)
    throw InputError("", "train_identities",
                     "must be in [0, num_identities): 0 = one pool, else the test pool "
                     "needs at least one identity");
}

IdentityPool AppearanceModel::pool(bool test) const {
  if (config_.train_identities == 0) return {0, config_.num_identities};
  return test ? IdentityPool{config_.train_identities, config_.num_identities}
              : IdentityPool{0, config_.train_identities};
}

IdentityPool AppearanceModel::pool_of(int identity) const {
  return pool(config_.train_identities > 0 && identity >= config_.train_identities);
}

Appearance AppearanceModel::draw(int identity) const {
  const uint64_t id = static_cast<uint64_t>(identity);
  auto stream = [&](IdentitySubStream sub) {
    return Rng::stream({config_.seed, kIdentityStream, id, static_cast<uint64_t>(sub)});
  };
  Appearance a;
  a.identity = identity;
  {
    Rng rng = stream(kBodySub);
    const bool long_hair = rng.bernoulli(0.45);
    const bool broad = rng.bernoulli(0.5);
    // Base order: slim_short, slim_long, broad_short, broad_long (shipped_human_files()).
    a.base_model = ((broad ? 2 : 0) + (long_hair ? 1 : 0)) % config_.num_base_models;
    const double mean = (long_hair ? 1.65 : 1.76) + (broad ? 0.02 : -0.01);
    a.height_m = std::clamp(rng.normal(mean, 0.07), 1.50, 1.95);
    a.build = std::clamp(rng.normal(broad ? 0.3 : -0.3, 0.3), -1.0, 1.0);
  }
  {
    Rng rng = stream(kSkinHairSub);
    const double tone = rng.uniform();
    Eigen::Vector3f s = skin_tone(tone);
    const float k = static_cast<float>(rng.uniform(0.96, 1.04));
    a.skin = solid(srgb_to_linear(std::min(1.0f, s.x() * k), std::min(1.0f, s.y() * k),
                                  std::min(1.0f, s.z() * k)));
    a.hair = solid(jittered(rng, pick(rng, hair_palette(tone > 0.6)), 0.1, 0.03));
    a.eyes = solid(jittered(rng, pick(rng, eye_palette()), 0.1, 0.03));
  }
  {
    Rng rng = stream(kUpperSub);
    if (rng.bernoulli(0.04)) {
      a.upper = denim(rng);  // denim jacket
    } else {
      a.upper = garment(rng, upper_palette(), 0.12, 0.08);
    }
  }
  {
    Rng rng = stream(kLowerSub);
    a.lower = rng.bernoulli(0.34) ? denim(rng) : garment(rng, lower_palette(), 0.0, 0.03);
  }
  {
    Rng rng = stream(kShoesSub);
    a.shoes = solid(jittered(rng, pick(rng, shoe_palette())));
  }
  {
    Rng rng = stream(kAccessorySub);
    a.has_hat = rng.bernoulli(0.15);
    a.hat = solid(jittered(rng, pick(rng, hat_palette())));
    a.has_bag = rng.bernoulli(0.20);
    a.bag = solid(jittered(rng, pick(rng, bag_palette())));
  }
  {
    Rng rng = stream(kTrimSub);
    a.has_trim = rng.bernoulli(0.85);
    a.trim = front_trim(rng, a.upper);
  }
  return a;
}

Appearance AppearanceModel::appearance(int identity) const {
  if (identity < 0 || identity >= config_.num_identities) {
    throw InputError("", "identity",
                     "identity " + std::to_string(identity) + " outside [0, " +
                         std::to_string(config_.num_identities) + ")");
  }
  Appearance a = draw(identity);
  Rng rng = Rng::stream({config_.seed, kIdentityStream, static_cast<uint64_t>(identity),
                         static_cast<uint64_t>(kLookalikeSub)});
  const IdentityPool pool = pool_of(identity);
  if (identity > pool.begin && rng.bernoulli(config_.lookalike_share)) {
    // Copy the clothing of an earlier identity of the same pool (its independent draw, so
    // look-alikes never chain) with a tiny perturbation; the body, skin and hair stay its own.
    const int source = rng.uniform_int(pool.begin, identity - 1);
    const Appearance s = draw(source);
    a.lookalike_of = source;
    a.upper = perturbed(rng, s.upper);
    a.lower = perturbed(rng, s.lower);
    a.shoes = perturbed(rng, s.shoes);
    a.has_hat = s.has_hat;
    a.hat = perturbed(rng, s.hat);
    a.has_bag = s.has_bag;
    a.bag = perturbed(rng, s.bag);
    a.has_trim = s.has_trim;
    a.trim = perturbed(rng, s.trim);
  }
  return a;
}

}  // namespace csrd
