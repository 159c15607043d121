#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "generator/renderer.h"
#include "generator/visible_boxes.h"
#include "render_test_scenes.h"

namespace csrd {
namespace {

using namespace render_test;

std::shared_ptr<const StaticScene> static_of(TriangleMesh mesh) {
  std::vector<TriangleMesh> meshes;
  meshes.push_back(std::move(mesh));
  return std::make_shared<const StaticScene>(std::move(meshes));
}

TEST(RenderView, DepthIsTheRangeAlongThePixelRay) {
  const double distance = 7.25;
  FrameScene scene(static_of(wall_mesh(distance, 50.0)), {});
  const PinholeCamera cam = make_camera(160, 120, Vec3(0, 0, 1.5), 0.0, 0.0);
  RenderSettings settings;
  settings.shade = false;
  const RenderedView view = render_view(scene, cam, Environment{}, settings, 1);
  ASSERT_EQ(view.depth.size(), 160u * 120u);
  EXPECT_TRUE(view.rgb.empty());
  // Pixel (80, 60) has its centre at (80.5, 60.5), half a pixel off the optical axis.
  for (const auto& [x, y] :
       std::vector<std::pair<int, int>>{{80, 60}, {0, 0}, {159, 119}, {13, 101}}) {
    const Vec3 d = cam.ray_direction_in_world(x + 0.5, y + 0.5);
    const double expected = distance / d.x();  // range = z / cos
    EXPECT_NEAR(view.depth[y * 160 + x], expected, 1e-3) << x << "," << y;
    EXPECT_EQ(view.ids[y * 160 + x], 0);
  }
  const Vec3 centre = cam.ray_direction_in_world(80.5, 60.5);
  EXPECT_LT(std::abs(view.depth[60 * 160 + 80] - distance / centre.x()), 1e-3);
}

TEST(RenderView, SkyIsInfiniteDepthAndNoId) {
  FrameScene scene(static_of(wall_mesh(10.0, 3.0)), {});
  const PinholeCamera cam = make_camera(160, 120, Vec3(0, 0, 0), 0.0, 0.0);
  const RenderedView view = render_view(scene, cam, Environment{}, RenderSettings{}, 3);
  // Corners look past the 6 m wall at 10 m.
  for (int pix : {0, 159, 119 * 160, 119 * 160 + 159}) {
    EXPECT_TRUE(std::isinf(view.depth[pix]) && view.depth[pix] > 0);
    EXPECT_EQ(view.ids[pix], 0);
  }
  EXPECT_TRUE(std::isfinite(view.depth[60 * 160 + 80]));
  // Sky above is bluer than it is red.
  EXPECT_GT(view.rgb[2], view.rgb[0]);
}

TEST(RenderView, IdBufferIsExactForABox) {
  // Camera at (0, 0, 1) looking +x at a box whose front face is x = 4.8.
  std::vector<PersonGeometry> people;
  people.push_back({42, box_mesh(Vec2(5.0, 0.0), Vec2(0.2, 0.3), 0.0, 1.8)});
  FrameScene scene(static_of(wall_mesh(20.0, 50.0)), std::move(people));
  const PinholeCamera cam = make_camera(160, 120, Vec3(0, 0, 1.0), 0.0, 0.0);
  const RenderedView view = render_view(scene, cam, Environment{}, RenderSettings{}, 5);
  int on = 0, checked = 0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const Vec3 d = cam.ray_direction_in_world(x + 0.5, y + 0.5);
      const double t = 4.8 / d.x();
      const double py = t * d.y(), pz = 1.0 + t * d.z();
      const double margin = std::min({0.3 - std::abs(py), pz, 1.8 - pz});
      if (std::abs(margin) < 1e-4) continue;  // on the silhouette within float precision
      ++checked;
      const int expected = margin > 0 ? 42 : 0;
      on += expected != 0;
      ASSERT_EQ(view.ids[y * 160 + x], expected) << x << "," << y;
      if (expected) EXPECT_NEAR(view.depth[y * 160 + x], t, 1e-3);
    }
  EXPECT_GT(on, 100);
  EXPECT_GT(checked, 19000);
}

TEST(RenderView, DeterministicAcrossThreadCounts) {
  std::vector<PersonGeometry> people;
  people.push_back({3, standin_person(Vec2(3.0, 0.5), 180.0, 1.75, 1)});
  people.push_back({4, standin_person(Vec2(5.0, -1.0), 90.0, 1.65, 2)});
  FrameScene scene(city_scene(), std::move(people));
  const PinholeCamera cam = make_camera(160, 120, Vec3(-2, 0, 1.6), 0.0, -3.0);
  Environment env;
  env.sun_azimuth_deg = 131.0;
  env.sun_elevation_deg = 38.0;
  RenderedView one, two, again;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = render_view(scene, cam, env, RenderSettings{}, 99);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = render_view(scene, cam, env, RenderSettings{}, 99);
    again = render_view(scene, cam, env, RenderSettings{}, 99);
  }
  EXPECT_EQ(one.rgb, two.rgb);
  EXPECT_EQ(one.ids, two.ids);
  EXPECT_EQ(0, std::memcmp(one.depth.data(), two.depth.data(), one.depth.size() * sizeof(float)));
  EXPECT_EQ(two.rgb, again.rgb);
  const RenderedView other = render_view(scene, cam, env, RenderSettings{}, 100);
  EXPECT_EQ(other.ids, one.ids);  // ids and depth never depend on the seed
  int id_pixels = 0;
  for (uint16_t id : one.ids) id_pixels += id != 0;
  EXPECT_GT(id_pixels, 200);
}

TEST(RenderView, RejectsBadSampleCounts) {
  FrameScene scene(static_of(wall_mesh(10.0, 3.0)), {});
  const PinholeCamera cam = make_camera(32, 24, Vec3(0, 0, 0), 0.0, 0.0);
  RenderSettings s;
  s.samples_per_pixel = 0;
  EXPECT_THROW(render_view(scene, cam, Environment{}, s, 1), InputError);
}

ViewSubjectAnnotation annotation_for(int id, const PinholeCamera& cam, const TriangleMesh& mesh) {
  ViewSubjectAnnotation a;
  a.id = id;
  a.bbox_full = projected_box(cam, mesh);
  return a;
}

TEST(VisibleBoxes, UnoccludedPersonIsFullyVisible) {
  const TriangleMesh person = standin_person(Vec2(4.0, 0.0), 180.0, 1.7, 0);
  std::vector<PersonGeometry> people;
  people.push_back({7, person});
  FrameScene scene(city_scene(), std::move(people));
  const PinholeCamera cam = make_camera(160, 120, Vec3(0, 0, 1.6), 0.0, -5.0);
  const RenderedView view = render_view(scene, cam, Environment{}, RenderSettings{}, 1);
  ViewAnnotation va;
  va.annotations.push_back(annotation_for(7, cam, person));
  va.annotations.push_back(annotation_for(8, cam, person));  // not in the image: removed
  apply_id_buffer(va, scene, cam, view);
  ASSERT_EQ(va.annotations.size(), 1u);
  const auto& a = va.annotations[0];
  ASSERT_TRUE(a.bbox_visible && a.visible_fraction);
  EXPECT_DOUBLE_EQ(*a.visible_fraction, 1.0);
  const Box& v = *a.bbox_visible;
  EXPECT_GE(v[0], std::max(0.0, a.bbox_full[0]));
  EXPECT_GE(v[1], std::max(0.0, a.bbox_full[1]));
  EXPECT_LE(v[2], std::min(160.0, a.bbox_full[2]));
  EXPECT_LE(v[3], std::min(120.0, a.bbox_full[3]));
  EXPECT_GT(v[2] - v[0], 3);
  EXPECT_GT(v[3] - v[1], 20);
}

TEST(VisibleBoxes, HalfHiddenBehindAWall) {
  // A box person 1.8 m tall at 6 m; a wall in front covers it up to the height where
  // the camera's view line crosses z = 0.9 m at the box.
  const TriangleMesh person = box_mesh(Vec2(6.0, 0.0), Vec2(0.2, 0.3), 0.0, 1.8);
  std::vector<PersonGeometry> people;
  people.push_back({5, person});
  // Camera at z = 0.9: a wall at x = 3 up to z = 0.9 hides exactly the lower half.
  TriangleMesh wall = wall_mesh(3.0, 5.0, -5.0, 0.9);
  FrameScene scene(static_of(std::move(wall)), std::move(people));
  const PinholeCamera cam = make_camera(160, 120, Vec3(0, 0, 0.9), 0.0, 0.0, 400.0);
  const RenderedView view = render_view(scene, cam, Environment{}, RenderSettings{}, 1);
  ViewAnnotation va;
  va.annotations.push_back(annotation_for(5, cam, person));
  apply_id_buffer(va, scene, cam, view);
  ASSERT_EQ(va.annotations.size(), 1u);
  EXPECT_NEAR(*va.annotations[0].visible_fraction, 0.5, 0.04);
  EXPECT_LE((*va.annotations[0].bbox_visible)[3], 60.0 + 1e-9);  // only the upper half
}

}  // namespace
}  // namespace csrd
