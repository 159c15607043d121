// Renderer benchmark: images/s and rays/s of render_view on the first-person views of
// two generated csrd5 frames, and the ray rate of a bare Embree primary-ray loop (coherent
// 16-ray packets, nothing else) over the same scene and cameras; the ratio of the two
// rates is printed at the end of the run.
//
//   render_bench [--benchmark_min_time=2] [--width=1024 --height=768 --spp=4]
//   render_bench --write-images=/tmp/render_   (writes fpv1..10.png and top1..2.png)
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

#include "generator/embree_scene.h"
#include "generator/frame_builder.h"
#include "generator/image_io.h"
#include "generator/renderer.h"
#include "generator/scene_config.h"

namespace csrd {
namespace {

int g_width = 1024, g_height = 768, g_spp = 4;
std::map<std::string, double> g_rays_per_s;

// The frames `csrd generate --preset csrd5` makes (real humans, cameras on the wearers'
// heads, the top camera): the same scenes the dataset renders.
struct BenchScene {
  std::vector<BuiltFrame> frames;
  std::vector<std::pair<const BuiltFrame*, PinholeCamera>> cameras;  // first-person views
  std::vector<std::pair<const BuiltFrame*, PinholeCamera>> tops;
  size_t people = 0;
};

const BenchScene& bench_scene() {
  static const BenchScene s = [] {
    BenchScene out;
    ConfigRequest request;
    request.preset = "csrd5";
    request.frames = 2;
    request.set = {"image.width=" + std::to_string(g_width),
                   "image.height=" + std::to_string(g_height)};
    const FrameBuilder builder(resolve_config(request));
    for (int f = 0; f < 2; ++f) out.frames.push_back(builder.build(f, ListingRule::kAllInView));
    for (const auto& frame : out.frames) {
      for (const auto& cam : frame.annotation.cameras) out.cameras.push_back({&frame, cam.camera});
      out.tops.push_back({&frame, frame.annotation.top.camera});
      out.people += frame.people.size();
    }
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
    const auto& [frame, camera] = s.cameras[k++ % s.cameras.size()];
    const RenderedView v =
        render_view(*frame->scene, camera, frame->annotation.environment, settings, k);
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
    const auto& [frame, camera] = s.cameras[k++ % s.cameras.size()];
    const RenderedView v =
        render_view(*frame->scene, camera, frame->annotation.environment, settings, k);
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
    const auto& [frame, cam] = s.cameras[k++ % s.cameras.size()];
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
                                rtcIntersect16(valid, frame->scene->handle(), &context, &rh);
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
// Writes every bench view (first-person and top) as PNG, for looking at them.
void write_images(const std::string& prefix) {
  const BenchScene& s = bench_scene();
  RenderSettings settings;
  settings.samples_per_pixel = g_spp;
  auto write = [&](const std::vector<std::pair<const BuiltFrame*, PinholeCamera>>& views,
                   const std::string& kind) {
    for (size_t k = 0; k < views.size(); ++k) {
      const auto& [frame, camera] = views[k];
      const RenderedView v =
          render_view(*frame->scene, camera, frame->annotation.environment, settings, k);
      const std::string name = prefix + kind + std::to_string(k + 1) + ".png";
      write_rgb_image(name, v.width, v.height, v.rgb, 92);
      std::printf("wrote %s\n", name.c_str());
    }
  };
  write(s.cameras, "fpv");
  write(s.tops, "top");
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
  std::printf(
      "scenes: 2 generated csrd5 frames, %zu people, 10 first-person views, %dx%d, spp %d\n",
      bench_scene().people, g_width, g_height, g_spp);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (g_rays_per_s.count("render") && g_rays_per_s.count("bare"))
    std::printf("renderer rays/s %.3g, bare Embree primary rays/s %.3g, ratio %.2f\n",
                g_rays_per_s["render"], g_rays_per_s["bare"],
                g_rays_per_s["render"] / g_rays_per_s["bare"]);
  return 0;
}
