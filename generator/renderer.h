// The Embree renderer: RGB (sun with hard shadows + occluded sky light, procedural
// textures, sky background), depth (range along the pixel ray) and subject ids of one
// pinhole view of a FrameScene.
//
// Passes (renderer.cpp), over 16x16-pixel tiles:
//   1. centre rays: one ray through every pixel centre (16-ray packets over 4x4 pixel
//      blocks) plus its sun shadow ray; ids and depth come from it;
//   2. edge classification: pixels whose centre hit differs from a neighbour's in
//      object, material, plane, crease or sun visibility;
//   3. samples: other pixels are shaded from their centre hit with `sky_samples` sky
//      rays; edges get `samples_per_pixel` stratified refinement rays, each shaded with
//      its own shadow and sky ray;
//   4. occlusion: the tile's shadow and sky rays in full packets;
//   5. sky filter: every sample averages sky visibility over the samples of the same
//      surface and orientation around it, 5x5 pixels for centre-shaded ones and 3x3 for
//      edge samples (most pixels of a person are edges);
//   6. composition: lighting, haze, sRGB.
// Every random number of a pixel comes from a stream derived from (pixel_seed, x, y), so
// images do not depend on threads or tile order.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/annotation.h"
#include "core/camera.h"
#include "generator/embree_scene.h"

namespace csrd {

struct RenderSettings {
  int samples_per_pixel = 4;  // stratified anti-aliasing samples on edges, RGB only (1..64)
  bool shade = true;          // false: ids + depth only (rgb stays empty)
  int sky_samples = 1;        // sky-occlusion rays per shaded pixel (filtered over 5x5 pixels)
  float sky_occlusion_radius_m = 3.0f;  // beyond this an occluder does not darken sky light
  // Every pixel takes the edge path (samples_per_pixel rays, its own sky rays, no sky
  // filter): the brute-force reference the quality benchmark compares against.
  bool refine_every_pixel = false;
};

struct RenderedView {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;   // sRGB 8-bit interleaved, row-major
  std::vector<float> depth;   // range along the pixel ray, m; +inf for sky
  std::vector<uint16_t> ids;  // subject id of the pixel-centre ray, 0 = not a person
  uint64_t rays_traced = 0;   // every ray (primary, shadow, sky occlusion), for benchmarks
};

RenderedView render_view(const FrameScene& scene, const PinholeCamera& camera,
                         const Environment& env, const RenderSettings& settings,
                         uint64_t pixel_seed);

// Camera rays in float, exactly as the renderer makes them: the unit world direction
// through image point (u, v) (pixel centres at +0.5).
struct CameraRays {
  explicit CameraRays(const PinholeCamera& camera);
  Eigen::Vector3f origin;
  Eigen::Matrix3f world_from_pixel;  // R^T K^-1
  Eigen::Vector3f direction(float u, float v) const {
    return (world_from_pixel * Eigen::Vector3f(u, v, 1.0f)).normalized();
  }
};

// Subject ids of the pixel-centre rays over [x0, x1) x [y0, y1) traced with `mask`,
// row-major into `ids` (resized); the same rays as render_view's id buffer.
void trace_centre_ids(const FrameScene& scene, const PinholeCamera& camera, int x0, int y0, int x1,
                      int y1, unsigned mask, std::vector<uint16_t>& ids);

}  // namespace csrd
