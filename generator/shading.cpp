#include "generator/shading.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/geometry.h"

namespace csrd {

SunSky make_sun_sky(const Environment& env) {
  SunSky sky;
  const double el_deg = std::max(1.0, std::min(90.0, env.sun_elevation_deg));
  const double el = deg_to_rad(el_deg), az = deg_to_rad(env.sun_azimuth_deg);
  sky.to_sun = Eigen::Vector3f(static_cast<float>(std::cos(el) * std::cos(az)),
                               static_cast<float>(std::cos(el) * std::sin(az)),
                               static_cast<float>(std::sin(el)));
  // Kasten-Young air mass; the extinction per channel reddens a low sun. Normalised so
  // a sun at the zenith is white.
  const double airmass = 1.0 / (std::sin(el) + 0.50572 * std::pow(el_deg + 6.07995, -1.6364));
  const double tau[3] = {0.05, 0.11, 0.24};
  for (int c = 0; c < 3; ++c)
    sky.sun_irradiance[c] = static_cast<float>(1.0 * std::exp(-tau[c] * (airmass - 1.0)));
  const float day = static_cast<float>(0.55 + 0.45 * std::sin(el));
  const Rgb warm = sky.sun_irradiance / sky.sun_irradiance.maxCoeff();
  sky.sky_zenith = Rgb(0.13f, 0.27f, 0.62f) * day;
  sky.sky_horizon =
      shading_detail::mix(Rgb(0.62f, 0.72f, 0.86f), Rgb(0.80f, 0.72f, 0.62f).cwiseProduct(warm),
                          0.25f * (1.0f - day)) *
      day;
  sky.ground_haze = Rgb(0.50f, 0.52f, 0.54f) * day;
  sky.sky_ambient = Rgb(0.30f, 0.35f, 0.45f) * day;
  sky.ground_bounce = Rgb(0.12f, 0.11f, 0.10f) * day;
  return sky;
}

// sRGB encoding through a table over [0, 1], built once at load time (no static-init
// guard on the per-pixel path).
const std::array<uint8_t, 4097> shading_detail::kSrgbTable = [] {
  std::array<uint8_t, 4097> t{};
  for (int i = 0; i <= 4096; ++i) {
    const double l = i / 4096.0;
    const double s = l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
    t[i] = static_cast<uint8_t>(std::lround(std::min(1.0, std::max(0.0, s)) * 255.0));
  }
  return t;
}();

}  // namespace csrd
