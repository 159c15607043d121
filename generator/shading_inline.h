// Inline definitions of the per-pixel shading functions declared in shading.h: the
// renderer calls them several times per sample, and out-of-line calls returning
// Eigen vectors through memory were a visible share of its shading time.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "generator/shading.h"

namespace csrd {

namespace shading_detail {

inline float clamp01(float x) { return std::min(1.0f, std::max(0.0f, x)); }
inline float smoothstep(float a, float b, float x) {
  const float t = clamp01((x - a) / (b - a));
  return t * t * (3.0f - 2.0f * t);
}
inline Rgb mix(const Rgb& a, const Rgb& b, float t) { return a + (b - a) * t; }

// Integer lattice hash to [0, 1) (a murmur-style finaliser; platform independent).
inline float hash2(int32_t x, int32_t y, uint32_t seed) {
  uint32_t h = static_cast<uint32_t>(x) * 0x8da6b343u ^ static_cast<uint32_t>(y) * 0xd8163841u ^
               seed * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

// Value noise in [0, 1] with smooth interpolation between lattice points.
inline float value_noise(float x, float y, uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int32_t ix = static_cast<int32_t>(fx), iy = static_cast<int32_t>(fy);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const float a = hash2(ix, iy, seed), b = hash2(ix + 1, iy, seed);
  const float c = hash2(ix, iy + 1, seed), d = hash2(ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

// Noise of lattice frequency `freq` per meter, faded to its mean 0.5 once the pixel
// footprint covers a lattice cell (a cheap band limit).
inline float filtered_noise(const Eigen::Vector2f& uv, float freq, float footprint_m,
                            uint32_t seed) {
  const float fade = 1.0f - smoothstep(0.2f, 0.7f, footprint_m * freq);
  if (fade <= 0.0f) return 0.5f;
  return 0.5f + (value_noise(uv.x() * freq, uv.y() * freq, seed) - 0.5f) * fade;
}

// Integral of a pulse train that is 1 on [0, duty) of each unit period.
inline float pulse_integral(float x, float duty) {
  const float f = std::floor(x);
  return f * duty + std::min(x - f, duty);
}

// Share of the box [x - w/2, x + w/2] covered by the pulse train (box-filtered pulse).
inline float filtered_pulse(float x, float duty, float width) {
  if (width < 1e-4f) return (x - std::floor(x)) < duty ? 1.0f : 0.0f;
  if (width > 4.0f) return duty;  // many periods: the mean
  return (pulse_integral(x + 0.5f * width, duty) - pulse_integral(x - 0.5f * width, duty)) / width;
}

// Coverage of a rectangle [lo, hi) per period (in period units) along one axis.
inline float filtered_band(float x, float lo, float hi, float width) {
  return filtered_pulse(x - lo, hi - lo, width);
}

// The larger footprint axis: what noise (no preferred axis) is band-limited to.
inline float footprint_max(const Eigen::Vector2f& fp) { return std::max(fp.x(), fp.y()); }

inline Rgb paving(const Material& m, const Eigen::Vector2f& uv, const Eigen::Vector2f& fp) {
  const float s = m.pattern_scale;
  const float x = uv.x() * s, y = uv.y() * s, wx = fp.x() * s, wy = fp.y() * s;
  // Per-slab tint, faded to its mean when slabs shrink below a few pixels.
  const float tint_fade = 1.0f - smoothstep(0.15f, 0.6f, std::max(wx, wy));
  const float tint =
      hash2(static_cast<int32_t>(std::floor(x)), static_cast<int32_t>(std::floor(y)), 7u);
  Rgb slab = mix(m.albedo, m.albedo2, 0.4f * (0.5f + (tint - 0.5f) * tint_fade));
  const float grain = filtered_noise(uv, 18.0f, footprint_max(fp), 11u);
  slab *= 0.9f + 0.2f * grain;
  const float joint = 0.012f * s;  // 12 mm joints
  const float ju = filtered_pulse(x, joint, wx), jv = filtered_pulse(y, joint, wy);
  const float j = 1.0f - (1.0f - ju) * (1.0f - jv);
  return mix(slab, m.albedo2 * 0.55f, j);
}

inline Rgb brick(const Material& m, const Eigen::Vector2f& uv, const Eigen::Vector2f& fp) {
  const float s = m.pattern_scale;
  const float course = 0.075f, length = 0.24f, mortar = 0.012f;
  const float y = uv.y() * s / course, w_y = fp.y() * s / course;
  const float row = std::floor(y);
  const float x = uv.x() * s / length + 0.5f * (static_cast<int>(row) & 1),
              w_x = fp.x() * s / length;
  const float fade = 1.0f - smoothstep(0.2f, 0.7f, w_y);
  const float tint = hash2(static_cast<int32_t>(std::floor(x)), static_cast<int32_t>(row), 3u);
  const Rgb b = m.albedo * (1.0f + 0.35f * (tint - 0.5f) * fade);
  const float mu = filtered_pulse(x, mortar / length, w_x),
              mv = filtered_pulse(y, mortar / course, w_y);
  const float j = 1.0f - (1.0f - mu) * (1.0f - mv);
  return mix(b, m.albedo2, j);
}

// Facade texture: wall colour albedo with a grid of framed windows (glass albedo2),
// bays of 2.8 m and floors of 3.2 m divided by pattern_scale.
inline Rgb windows(const Material& m, const Eigen::Vector2f& uv, const Eigen::Vector2f& fp) {
  const float s = m.pattern_scale;
  const float bay = 2.8f / s, floor_h = 3.2f / s;
  const float x = uv.x() / bay, y = uv.y() / floor_h, wx = fp.x() / bay, wy = fp.y() / floor_h;
  const float glass_u = filtered_band(x, 0.27f, 0.73f, wx);
  const float glass_v = filtered_band(y, 0.30f, 0.80f, wy);
  const float frame_u = filtered_band(x, 0.25f, 0.75f, wx);
  const float frame_v = filtered_band(y, 0.28f, 0.82f, wy);
  const float glass = glass_u * glass_v, frame = std::max(0.0f, frame_u * frame_v - glass);
  const float cornice = filtered_band(y, 0.0f, 0.04f, wy);
  Rgb wall = m.albedo * (0.92f + 0.16f * filtered_noise(uv, 1.5f, footprint_max(fp), 5u));
  wall = mix(wall, m.albedo * 0.75f, cornice);
  const Rgb frame_colour(0.75f, 0.74f, 0.70f);
  return wall * (1.0f - glass - frame) + m.albedo2 * glass + frame_colour * frame;
}

// sRGB encoding of [0, 1] in 4096 steps (shading.cpp builds it at load time).
extern const std::array<uint8_t, 4097> kSrgbTable;

}  // namespace shading_detail

inline Rgb pattern_albedo(const Material& m, const Eigen::Vector2f& uv, const Eigen::Vector2f& fp) {
  using namespace shading_detail;
  const float s = m.pattern_scale;
  const float fn = footprint_max(fp);  // noise has no preferred axis
  switch (m.pattern) {
    case Pattern::kSolid:
      return m.albedo;
    case Pattern::kStripes:
      return mix(m.albedo, m.albedo2, filtered_pulse(uv.y() * s, 0.5f, fp.y() * s));
    case Pattern::kChecks: {
      const float su = 2.0f * filtered_pulse(uv.x() * s, 0.5f, fp.x() * s) - 1.0f;
      const float sv = 2.0f * filtered_pulse(uv.y() * s, 0.5f, fp.y() * s) - 1.0f;
      return mix(m.albedo, m.albedo2, 0.5f - 0.5f * su * sv);
    }
    case Pattern::kDenim: {
      // The twill runs along u + v: its period is seen through both axes.
      const float twill =
          filtered_pulse((uv.x() + uv.y()) * s, 0.5f, 1.4f * 0.5f * (fp.x() + fp.y()) * s);
      const float n = filtered_noise(uv, 2.0f * s, fn, 13u);
      return mix(m.albedo, m.albedo2, 0.35f * twill + 0.4f * n);
    }
    case Pattern::kAsphalt: {
      const float g1 = filtered_noise(uv, 4.0f * s, fn, 17u);
      const float g2 = filtered_noise(uv, 16.0f * s, fn, 19u);
      const float patch = value_noise(uv.x() * 0.15f, uv.y() * 0.15f, 23u);
      return mix(m.albedo, m.albedo2, 0.45f * g1 + 0.3f * g2 + 0.25f * patch);
    }
    case Pattern::kPaving:
      return paving(m, uv, fp);
    case Pattern::kGrass: {
      const float n1 = filtered_noise(uv, s, fn, 29u);
      const float n2 = filtered_noise(uv, 4.0f * s, fn, 31u);
      const float n3 = filtered_noise(uv, 16.0f * s, fn, 37u);
      const float dry = value_noise(uv.x() * 0.3f, uv.y() * 0.3f, 41u);
      Rgb c = mix(m.albedo, m.albedo2, 0.3f * n1 + 0.35f * n2 + 0.35f * n3);
      return mix(c, Rgb(0.20f, 0.20f, 0.07f), 0.35f * smoothstep(0.55f, 0.9f, dry));
    }
    case Pattern::kBrick:
      return brick(m, uv, fp);
    case Pattern::kWindows:
      return windows(m, uv, fp);
    case Pattern::kBark: {
      const Eigen::Vector2f stretched(uv.x() * 3.0f, uv.y() * 0.3f);
      const float n = filtered_noise(stretched, s, fn * 3.0f, 43u);
      return mix(m.albedo, m.albedo2, n);
    }
    case Pattern::kLeaves: {
      const float n1 = filtered_noise(uv, s, fn, 47u);
      const float n2 = filtered_noise(uv, 3.0f * s, fn, 53u);
      return mix(m.albedo * 1.25f, m.albedo2, smoothstep(0.3f, 0.7f, 0.6f * n1 + 0.4f * n2));
    }
  }
  return m.albedo;
}

inline Rgb pattern_albedo(const Material& m, const Eigen::Vector2f& uv, float fp) {
  return pattern_albedo(m, uv, Eigen::Vector2f(fp, fp));
}

inline Rgb sky_radiance(const SunSky& sky, const Eigen::Vector3f& d) {
  using namespace shading_detail;
  const float dz = d.z();
  if (dz < 0.0f) return mix(sky.sky_horizon, sky.ground_haze, smoothstep(0.0f, 0.08f, -dz));
  const float t = (1.0f - dz) * (1.0f - dz) * (1.0f - dz);
  Rgb c = mix(sky.sky_zenith, sky.sky_horizon, t);
  const float mu = std::max(0.0f, d.dot(sky.to_sun));
  const float mu2 = mu * mu, mu8 = mu2 * mu2 * mu2 * mu2;
  const float mu64 = mu8 * mu8 * mu8 * mu8 * mu8 * mu8 * mu8 * mu8;
  c += sky.sun_irradiance * (0.12f * mu8 + 0.5f * mu64);
  return c;
}

inline Rgb hemisphere_irradiance(const SunSky& sky, const Eigen::Vector3f& n) {
  using namespace shading_detail;
  return mix(sky.ground_bounce, sky.sky_ambient, 0.5f + 0.5f * n.z());
}

inline Rgb apply_haze(const SunSky& sky, const Rgb& colour, float distance_m) {
  using namespace shading_detail;
  const float f = 1.0f - std::exp(-distance_m / sky.haze_distance_m);
  return mix(colour, sky.sky_horizon, f);
}

inline uint8_t linear_to_srgb8(float x) {
  using namespace shading_detail;
  // The shoulder maps [0.8, inf) to [0.8, 1).
  if (!(x > 0.0f)) return 0;
  if (x > 0.8f) x = 0.8f + 0.2f * (1.0f - std::exp(-(x - 0.8f) / 0.2f));
  return shading_detail::kSrgbTable[static_cast<int>(x * 4096.0f + 0.5f)];
}

}  // namespace csrd
