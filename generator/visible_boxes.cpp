#include "generator/visible_boxes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.h"

namespace csrd {

namespace {

struct IdStats {
  int x1 = std::numeric_limits<int>::max(), y1 = std::numeric_limits<int>::max();
  int x2 = -1, y2 = -1;  // inclusive pixel indices while counting
  long long pixels = 0;
};

}  // namespace

void apply_id_buffer(ViewAnnotation& view, const FrameScene& scene, const PinholeCamera& camera,
                     const RenderedView& rendered) {
  const int W = rendered.width, H = rendered.height;
  CSRD_CHECK(W == camera.width && H == camera.height, "rendered view and camera differ in size");
  CSRD_CHECK(rendered.ids.size() == static_cast<size_t>(W) * H, "id buffer has the wrong size");

  std::unordered_map<int, IdStats> stats;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int id = rendered.ids[static_cast<size_t>(y) * W + x];
      if (id == 0) continue;
      IdStats& s = stats[id];
      s.x1 = std::min(s.x1, x), s.y1 = std::min(s.y1, y);
      s.x2 = std::max(s.x2, x), s.y2 = std::max(s.y2, y);
      ++s.pixels;
    }

  std::unordered_map<int, size_t> person_index;
  for (size_t k = 0; k < scene.people().size(); ++k) person_index[scene.people()[k].subject_id] = k;

  std::vector<ViewSubjectAnnotation> kept;
  std::vector<uint16_t> alone;
  for (auto& a : view.annotations) {
    const auto it = stats.find(a.id);
    if (it == stats.end()) continue;  // not a single visible pixel
    const IdStats& s = it->second;
    // Region to trace alone: bbox_full clipped to the image, widened to the visible
    // pixels (a box from joints or a coarse hull may be a little too small).
    const int rx1 = std::max(0, std::min(s.x1, static_cast<int>(std::floor(a.bbox_full[0]))));
    const int ry1 = std::max(0, std::min(s.y1, static_cast<int>(std::floor(a.bbox_full[1]))));
    const int rx2 = std::min(W, std::max(s.x2 + 1, static_cast<int>(std::ceil(a.bbox_full[2]))));
    const int ry2 = std::min(H, std::max(s.y2 + 1, static_cast<int>(std::ceil(a.bbox_full[3]))));
    long long alone_pixels = 0;
    const auto pk = person_index.find(a.id);
    if (pk != person_index.end()) {
      const unsigned mask = FrameScene::person_mask(pk->second);
      trace_centre_ids(scene, camera, rx1, ry1, rx2, ry2, mask, alone);
      const CameraRays rays(camera);
      const int rw = rx2 - rx1;
      for (size_t i = 0; i < alone.size(); ++i) {
        if (alone[i] == a.id) {
          ++alone_pixels;
        } else if (alone[i] != 0) {
          // Another person shares the mask bit (more than 31 people): look past them.
          const int x = rx1 + static_cast<int>(i % rw), y = ry1 + static_cast<int>(i / rw);
          const Vec3 o = rays.origin.cast<double>();
          const Vec3 d = rays.direction(x + 0.5f, y + 0.5f).cast<double>();
          double t0 = 0.0;
          for (int guard = 0; guard < 64; ++guard) {
            const SceneHit h =
                scene.intersect(o, d, t0, std::numeric_limits<double>::infinity(), mask);
            if (!h.hit) break;
            if (h.subject_id == a.id) {
              ++alone_pixels;
              break;
            }
            t0 = h.t + 1e-4;
          }
        }
      }
    }
    alone_pixels = std::max(alone_pixels, s.pixels);  // the same rays: alone covers visible
    Box vis{static_cast<double>(s.x1), static_cast<double>(s.y1), static_cast<double>(s.x2 + 1),
            static_cast<double>(s.y2 + 1)};
    // Keep bbox_visible inside bbox_full (clipped to the image): a pixel whose centre
    // is inside the silhouette may reach up to half a pixel beyond the projected hull.
    const Box full_clipped{std::max(0.0, a.bbox_full[0]), std::max(0.0, a.bbox_full[1]),
                           std::min<double>(W, a.bbox_full[2]),
                           std::min<double>(H, a.bbox_full[3])};
    if (full_clipped[0] < full_clipped[2] && full_clipped[1] < full_clipped[3]) {
      vis[0] = std::max(vis[0], full_clipped[0]);
      vis[1] = std::max(vis[1], full_clipped[1]);
      vis[2] = std::min(vis[2], full_clipped[2]);
      vis[3] = std::min(vis[3], full_clipped[3]);
      if (vis[2] < vis[0]) vis[2] = vis[0];
      if (vis[3] < vis[1]) vis[3] = vis[1];
    }
    a.bbox_visible = vis;
    a.visible_fraction = static_cast<double>(s.pixels) / static_cast<double>(alone_pixels);
    kept.push_back(std::move(a));
  }
  view.annotations = std::move(kept);
}

}  // namespace csrd
