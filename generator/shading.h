// Surface and sky appearance for the renderer: procedural albedo of every Pattern in
// core/material.h, evaluated from UVs in meters and band-limited by the pixel
// footprint (so far-away textures fade to their mean instead of aliasing), and a sun +
// sky model driven by the frame's Environment. Colours are linear RGB.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "core/annotation.h"
#include "core/material.h"

namespace csrd {

using Rgb = Eigen::Vector3f;

struct SunSky {
  Eigen::Vector3f to_sun = Eigen::Vector3f::UnitZ();  // unit, world
  Rgb sun_irradiance = Rgb::Ones();  // on a surface facing the sun; warm at low elevation
  Rgb sky_zenith, sky_horizon;       // background radiance
  Rgb ground_haze;                   // below the horizon and for aerial perspective
  Rgb sky_ambient;                   // irradiance from the sky on an upward surface
  Rgb ground_bounce;                 // irradiance from below on a downward surface
  float haze_distance_m = 600.0f;    // extinction length of the aerial perspective
};

SunSky make_sun_sky(const Environment& env);

// Radiance of the sky seen along a unit world direction (horizon gradient, sun glow,
// a hazy band at the horizon and a ground-haze colour below it).
inline Rgb sky_radiance(const SunSky& sky, const Eigen::Vector3f& direction);

// Unoccluded hemispherical irradiance for a surface with unit normal n (sky from above,
// ground bounce from below); the renderer multiplies it by ambient occlusion.
inline Rgb hemisphere_irradiance(const SunSky& sky, const Eigen::Vector3f& n);

// Mixes a surface colour into the haze by distance (aerial perspective).
inline Rgb apply_haze(const SunSky& sky, const Rgb& colour, float distance_m);

// Albedo of `m` at uv (meters) for a pixel footprint of `footprint_m` (the width of
// one pixel on the surface); details smaller than the footprint average out.
inline Rgb pattern_albedo(const Material& m, const Eigen::Vector2f& uv, float footprint_m);
// The same with the footprint's extent along u and along v: an oblique surface's pixel
// covers far more along the view direction than across it, and a line pattern across
// that direction is filtered by the long extent.
inline Rgb pattern_albedo(const Material& m, const Eigen::Vector2f& uv,
                          const Eigen::Vector2f& footprint_uv_m);

// Linear [0, inf) to 8-bit sRGB with a soft shoulder above 0.8 instead of hard clipping.
inline uint8_t linear_to_srgb8(float linear);

}  // namespace csrd

#include "generator/shading_inline.h"  // IWYU pragma: export
