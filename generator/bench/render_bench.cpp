// Renderer benchmark: images/s and rays/s of render_view on first-person views of a
// city with people, and the ray rate of a bare Embree primary-ray loop (coherent
// 16-ray packets, nothing else) over the same scene and cameras; the ratio of the two
// rates is printed at the end of the run.
//
//   render_bench [--benchmark_min_time=2] [--width=1024 --height=768 --spp=4]
//   render_bench --write-images=/tmp/render_   (writes fpv1..5.png and top.png)
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include "core/json_io.h"
#include "core/rng.h"
#include "generator/city_layout.h"
#include "generator/city_meshes.h"
#include "generator/embree_scene.h"
#include "generator/image_io.h"
#include "generator/mesh_builder.h"
#include "generator/renderer.h"
#include "generator/scene_config.h"

namespace csrd {
namespace {

int g_width = 1024, g_height = 768, g_spp = 4;
std::map<std::string, double> g_rays_per_s;

// Stand-in person: legs, torso, arms, head as ellipsoids (about 2,500 triangles).
TriangleMesh standin(const Vec2& at, double yaw_deg, double h, int look) {
  TriangleMesh mesh;
  MeshBuilder b(mesh);
  auto solid = [](float r, float g, float bl) {
    Material m;
    m.albedo = Eigen::Vector3f(r, g, bl);
    return m;
  };
  Material shirt =
      solid(0.5f - 0.1f * (look % 4), 0.15f + 0.1f * (look % 3), 0.1f + 0.15f * (look % 5));
  shirt.albedo2 = Eigen::Vector3f(0.8f, 0.8f, 0.75f);
  shirt.pattern = look % 2 ? Pattern::kStripes : Pattern::kChecks;
  shirt.pattern_scale = 8.0f;
  Material jeans = solid(0.08f, 0.12f, 0.25f);
  jeans.albedo2 = Eigen::Vector3f(0.15f, 0.2f, 0.35f);
  jeans.pattern = Pattern::kDenim;
  jeans.pattern_scale = 60.0f;
  const uint16_t skin = b.material(solid(0.55f, 0.38f, 0.28f)), top = b.material(shirt),
                 legs = b.material(jeans), hair = b.material(solid(0.05f, 0.035f, 0.02f));
  const Vec2 side(-std::sin(deg_to_rad(yaw_deg)), std::cos(deg_to_rad(yaw_deg)));
  for (double s : {-1.0, 1.0})
    b.ellipsoid(Vec3(at.x() + s * 0.1 * side.x(), at.y() + s * 0.1 * side.y(), 0.25 * h),
                Vec3(0.08, 0.08, 0.25 * h), 16, legs);
  b.ellipsoid(Vec3(at.x(), at.y(), 0.64 * h), Vec3(0.22, 0.22, 0.17 * h), 24, top);
  for (double s : {-1.0, 1.0})
    b.ellipsoid(Vec3(at.x() + s * 0.25 * side.x(), at.y() + s * 0.25 * side.y(), 0.6 * h),
                Vec3(0.05, 0.05, 0.16 * h), 12, top);
  b.ellipsoid(Vec3(at.x(), at.y(), 0.89 * h), Vec3(0.09, 0.09, 0.11 * h), 20, skin);
  b.ellipsoid(Vec3(at.x(), at.y(), 0.93 * h), Vec3(0.095, 0.095, 0.08 * h), 20, hair);
  return mesh;
}

struct BenchScene {
  std::unique_ptr<FrameScene> scene;
  std::vector<PinholeCamera> cameras;  // 5 first-person views
  Environment env;
};

const BenchScene& bench_scene() {
  static const BenchScene s = [] {
    BenchScene out;
    const SceneConfig config = config_from_json(Json::object(), "bench");
    const CityLayout layout = sample_city_layout(config, 0);
    CityMeshes m = build_city_meshes(layout);
    std::vector<TriangleMesh> meshes;
    meshes.push_back(std::move(m.ground));
    meshes.push_back(std::move(m.buildings));
    meshes.push_back(std::move(m.props));
    auto city = std::make_shared<const StaticScene>(std::move(meshes));
    Rng rng(Rng::stream({7, kFrameStream, 0}));
    std::vector<PersonGeometry> people;
    const Vec2 half = layout.area_half_m;
    for (int k = 0; k < 15; ++k) {
      Vec2 p(rng.uniform(-half.x() * 0.8, half.x() * 0.8),
             rng.uniform(-half.y() * 0.8, half.y() * 0.8));
      if (layout.obstacle_gap(p, 0.4) < 0.0) continue;
      people.push_back({k + 1, standin(p, rng.uniform(-180, 180), rng.uniform(1.55, 1.9), k)});
    }
    out.scene = std::make_unique<FrameScene>(city, std::move(people));
    for (int v = 0; v < 5; ++v) {
      const double a = deg_to_rad(-90.0 + 45.0 * v);  // cameras on an arc, looking inward
      const Vec3 pos(half.x() * 0.9 * std::cos(a), half.y() * 0.9 * std::sin(a), 1.62);
      PinholeCamera cam;
      cam.width = g_width;
      cam.height = g_height;
      cam.K = intrinsics_from_sensor(g_width, g_height, 5.7, 7.2, 5.4);
      Rigid3 world_from_cam = Rigid3::Identity();
      world_from_cam.linear() =
          world_from_cam_rotation(rad_to_deg(a) + 180.0 + rng.uniform(-15, 15), -3.0, 0.0);
      world_from_cam.translation() = pos;
      cam.cam_from_world = world_from_cam.inverse();
      out.cameras.push_back(cam);
    }
    out.env.sun_azimuth_deg = 131.0;
    out.env.sun_elevation_deg = 48.0;
    return out;
  }();
  return s;
}

void report(benchmark::State& state, const std::string& name, double images, double rays) {
  state.counters["images/s"] = benchmark::Counter(images, benchmark::Counter::kIsRate);
  state.counters["rays/s"] = benchmark::Counter(rays, benchmark::Counter::kIsRate);
  state.SetItemsProcessed(static_cast<int64_t>(images));
  (void)name;
}

void BM_RenderFpv(benchmark::State& state) {
  const BenchScene& s = bench_scene();
  RenderSettings settings;
  settings.samples_per_pixel = g_spp;
  double images = 0, rays = 0;
  size_t k = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const RenderedView v =
        render_view(*s.scene, s.cameras[k++ % s.cameras.size()], s.env, settings, k);
    benchmark::DoNotOptimize(v.rgb.data());
    images += 1;
    rays += static_cast<double>(v.rays_traced);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  g_rays_per_s["render"] = rays / secs;
  report(state, "render", images, rays);
}

void BM_RenderIdsDepthOnly(benchmark::State& state) {
  const BenchScene& s = bench_scene();
  RenderSettings settings;
  settings.shade = false;
  double images = 0, rays = 0;
  size_t k = 0;
  for (auto _ : state) {
    const RenderedView v =
        render_view(*s.scene, s.cameras[k++ % s.cameras.size()], s.env, settings, k);
    benchmark::DoNotOptimize(v.ids.data());
    images += 1;
    rays += static_cast<double>(v.rays_traced);
  }
  report(state, "ids", images, rays);
}

// The reference: one coherent 16-ray packet per 4x4 pixel block, same tiles and
// threads, results reduced to a checksum so nothing is optimised away.
void BM_BareEmbreePrimary(benchmark::State& state) {
  const BenchScene& s = bench_scene();
  double images = 0, rays = 0;
  size_t k = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const PinholeCamera& cam = s.cameras[k++ % s.cameras.size()];
    const CameraRays cr(cam);
    const int W = cam.width, H = cam.height;
    std::atomic<uint64_t> hits{0};
    tbb::parallel_for(tbb::blocked_range2d<int>(0, (H + 15) / 16, 0, (W + 15) / 16),
                      [&](const auto& r) {
                        RTCIntersectContext context;
                        rtcInitIntersectContext(&context);
                        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                        uint64_t local = 0;
                        for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
                          for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx)
                            for (int by = ty * 16; by < std::min(H, ty * 16 + 16); by += 4)
                              for (int bx = tx * 16; bx < std::min(W, tx * 16 + 16); bx += 4) {
                                RTCRayHit16 rh;
                                alignas(64) int valid[16];
                                for (int i = 0; i < 16; ++i) {
                                  const int x = bx + (i & 3), y = by + (i >> 2);
                                  valid[i] = x < W && y < H ? -1 : 0;
                                  const Eigen::Vector3f d = cr.direction(x + 0.5f, y + 0.5f);
                                  rh.ray.org_x[i] = cr.origin.x();
                                  rh.ray.org_y[i] = cr.origin.y();
                                  rh.ray.org_z[i] = cr.origin.z();
                                  rh.ray.dir_x[i] = d.x();
                                  rh.ray.dir_y[i] = d.y();
                                  rh.ray.dir_z[i] = d.z();
                                  rh.ray.tnear[i] = 0.0f;
                                  rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
                                  rh.ray.time[i] = 0.0f;
                                  rh.ray.mask[i] = 0xFFFFFFFFu;
                                  rh.ray.id[i] = i;
                                  rh.ray.flags[i] = 0;
                                  rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
                                  rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
                                }
                                rtcIntersect16(valid, s.scene->handle(), &context, &rh);
                                for (int i = 0; i < 16; ++i)
                                  local += valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
                              }
                        hits += local;
                      });
    benchmark::DoNotOptimize(hits.load());
    images += 1;
    rays += static_cast<double>(W) * H;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  g_rays_per_s["bare"] = rays / secs;
  report(state, "bare", images, rays);
}

}  // namespace
}  // namespace csrd

namespace csrd {
namespace {
// Writes every bench camera's image and a top view (straight down from 31 m, image
// x = world +x, image up = world +y) as PNG, for looking at them.
void write_images(const std::string& prefix) {
  const BenchScene& s = bench_scene();
  RenderSettings settings;
  settings.samples_per_pixel = g_spp;
  std::vector<PinholeCamera> cams = s.cameras;
  PinholeCamera top;
  top.width = g_width;
  top.height = g_height;
  top.K = intrinsics_from_sensor(g_width, g_height, 5.7, 7.2, 5.4);
  Mat3 world_from_cam;
  world_from_cam.col(0) = Vec3::UnitX();   // image x = world +x
  world_from_cam.col(1) = -Vec3::UnitY();  // image down = world -y
  world_from_cam.col(2) = -Vec3::UnitZ();  // looking down
  Rigid3 wfc = Rigid3::Identity();
  wfc.linear() = world_from_cam;
  wfc.translation() = Vec3(0, 0, 31.0);
  top.cam_from_world = wfc.inverse();
  cams.push_back(top);
  for (size_t k = 0; k < cams.size(); ++k) {
    const RenderedView v = render_view(*s.scene, cams[k], s.env, settings, k);
    const std::string name = k + 1 == cams.size() ? "top" : "fpv" + std::to_string(k + 1);
    write_rgb_image(prefix + name + ".png", v.width, v.height, v.rgb, 92);
    std::printf("wrote %s%s.png\n", prefix.c_str(), name.c_str());
  }
}
}  // namespace
}  // namespace csrd

int main(int argc, char** argv) {
  using namespace csrd;
  std::vector<char*> args;
  std::string image_prefix;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--width=", 8) == 0)
      g_width = std::atoi(argv[i] + 8);
    else if (std::strncmp(argv[i], "--height=", 9) == 0)
      g_height = std::atoi(argv[i] + 9);
    else if (std::strncmp(argv[i], "--spp=", 6) == 0)
      g_spp = std::atoi(argv[i] + 6);
    else if (std::strncmp(argv[i], "--write-images=", 15) == 0)
      image_prefix = argv[i] + 15;
    else
      args.push_back(argv[i]);
  }
  if (!image_prefix.empty()) {
    write_images(image_prefix);
    return 0;
  }
  int n = static_cast<int>(args.size());
  benchmark::RegisterBenchmark("BareEmbreePrimary", BM_BareEmbreePrimary)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("RenderFpv", BM_RenderFpv)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("RenderIdsDepthOnly", BM_RenderIdsDepthOnly)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::Initialize(&n, args.data());
  std::printf("scene: city layout 0 + %zu stand-in people, %dx%d, spp %d\n",
              bench_scene().scene->people().size(), g_width, g_height, g_spp);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (g_rays_per_s.count("render") && g_rays_per_s.count("bare"))
    std::printf("renderer rays/s %.3g, bare Embree primary rays/s %.3g, ratio %.2f\n",
                g_rays_per_s["render"], g_rays_per_s["bare"],
                g_rays_per_s["render"] / g_rays_per_s["bare"]);
  return 0;
}
