// Generator stages on the speed frames: scene sampling (a frame's people, cameras and
// annotations with its Embree scene, no rendering), rendering (first-person view, top
// view, ids + depth only, and a bare Embree primary-ray loop over the same scenes and
// cameras), the ray-rate ratio of the two measured side by side, visible boxes, image
// files, one whole generated frame, and the simulated detector.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/quality/qualityssim.hpp>

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <limits>
#include <map>
#include <memory>

#include "benchmarks/speed_data.h"
#include "core/rng.h"
#include "generator/dataset_writer.h"
#include "generator/embree_scene.h"
#include "generator/image_io.h"
#include "generator/renderer.h"
#include "generator/visible_boxes.h"

namespace csrd::speed {
namespace {

using Clock = std::chrono::steady_clock;

struct View {
  const BuiltFrame* frame;
  const PinholeCamera* camera;
  int view;  // 0 = top
};

std::vector<View> fpv_views() {
  std::vector<View> out;
  for (const BuiltFrame& f : speed_data().built)
    for (const auto& c : f.annotation.cameras) out.push_back({&f, &c.camera, c.view});
  return out;
}

std::vector<View> top_views() {
  std::vector<View> out;
  for (const BuiltFrame& f : speed_data().built) out.push_back({&f, &f.annotation.top.camera, 0});
  return out;
}

// The seed dataset_writer gives the view's pixels, so the benchmark renders the very
// images of the dataset.
uint64_t pixel_seed(const View& v) {
  return hash_keys({speed_data().config.seed, kRenderStream,
                    static_cast<uint64_t>(v.frame->annotation.frame),
                    static_cast<uint64_t>(v.view)});
}

RenderSettings render_settings() {
  RenderSettings s;
  s.samples_per_pixel = speed_data().config.samples_per_pixel;
  return s;
}

void set_rates(benchmark::State& state, double images, double rays) {
  state.SetItemsProcessed(static_cast<int64_t>(images));
  state.counters["images/s"] = benchmark::Counter(images, benchmark::Counter::kIsRate);
  if (rays > 0) state.counters["rays/s"] = benchmark::Counter(rays, benchmark::Counter::kIsRate);
}

// ---- scene sampling ------------------------------------------------------------------

void build_frames(benchmark::State& state, ListingRule rule) {
  const SpeedData& d = speed_data();
  size_t k = 0;
  for (auto _ : state) {
    BuiltFrame f = d.builder->build(d.annotations[k++ % d.annotations.size()].frame, rule);
    benchmark::DoNotOptimize(f.scene.get());
  }
  state.SetItemsProcessed(static_cast<int64_t>(k));
  state.counters["frames/s"] = benchmark::Counter(k, benchmark::Counter::kIsRate);
}

// What `csrd generate` builds per frame before rendering (people drawn, placed and
// posed, cameras on the wearers, Embree scene committed, every view annotated).
void BM_SceneBuildFrame(benchmark::State& state) { build_frames(state, ListingRule::kAllInView); }
BENCHMARK(BM_SceneBuildFrame)
    ->Name("scene/build_frame")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same with the annotation-only listing rule of `csrd generate --no-images`.
void BM_SceneBuildFrameNoImages(benchmark::State& state) {
  build_frames(state, ListingRule::kSampledSurface);
}
BENCHMARK(BM_SceneBuildFrameNoImages)
    ->Name("scene/build_frame_no_images")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// ---- rendering -----------------------------------------------------------------------

void render_views(benchmark::State& state, const std::vector<View>& views, bool shade) {
  RenderSettings settings = render_settings();
  settings.shade = shade;
  double images = 0, rays = 0;
  size_t k = 0;
  for (auto _ : state) {
    const View& v = views[k++ % views.size()];
    const RenderedView r = render_view(*v.frame->scene, *v.camera, v.frame->annotation.environment,
                                       settings, pixel_seed(v));
    benchmark::DoNotOptimize(r.ids.data());
    images += 1;
    rays += static_cast<double>(r.rays_traced);
  }
  set_rates(state, images, rays);
}

void BM_RenderFpv(benchmark::State& state) { render_views(state, fpv_views(), true); }
BENCHMARK(BM_RenderFpv)->Name("render/fpv")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderTop(benchmark::State& state) { render_views(state, top_views(), true); }
BENCHMARK(BM_RenderTop)->Name("render/top")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderFpvIdsDepth(benchmark::State& state) { render_views(state, fpv_views(), false); }
BENCHMARK(BM_RenderFpvIdsDepth)
    ->Name("render/fpv_ids_depth_only")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The frame's triangles as plain Embree geometry: the static city instanced into a
// top-level scene with the people, as FrameScene does, but with Embree's own hit
// decisions (no grown triangles, no csrd filter functions).
class PlainScene {
 public:
  explicit PlainScene(const FrameScene& frame) {
    city_ = rtcNewScene(embree_device());
    rtcSetSceneBuildQuality(city_, RTC_BUILD_QUALITY_HIGH);
    const auto& meshes = frame.city().meshes();
    for (size_t i = 0; i < meshes.size(); ++i) add(city_, meshes[i], static_cast<unsigned>(i));
    rtcCommitScene(city_);
    top_ = rtcNewScene(embree_device());
    rtcSetSceneBuildQuality(top_, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry instance = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(instance, city_);
    const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcCommitGeometry(instance);
    rtcAttachGeometryByID(top_, instance, 0);
    rtcReleaseGeometry(instance);
    for (size_t k = 0; k < frame.people().size(); ++k)
      add(top_, frame.people()[k].mesh, static_cast<unsigned>(k + 1));
    rtcCommitScene(top_);
    check_embree("building the plain benchmark scene");
  }
  ~PlainScene() {
    rtcReleaseScene(top_);
    rtcReleaseScene(city_);
  }
  PlainScene(const PlainScene&) = delete;
  PlainScene& operator=(const PlainScene&) = delete;
  RTCScene handle() const { return top_; }

 private:
  static void add(RTCScene scene, const TriangleMesh& mesh, unsigned id) {
    RTCGeometry geom = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.positions.size()));
    for (size_t i = 0; i < mesh.positions.size(); ++i)
      std::copy(mesh.positions[i].data(), mesh.positions[i].data() + 3, v + 3 * i);
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.num_triangles()));
    std::copy(mesh.indices.begin(), mesh.indices.end(), idx);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene, geom, id);
    rtcReleaseGeometry(geom);
  }
  RTCScene city_ = nullptr, top_ = nullptr;
};

// The plain scene of a frame, built once per frame scene.
const PlainScene& plain_scene(const FrameScene& frame) {
  static std::map<const FrameScene*, std::unique_ptr<PlainScene>> cache;
  auto& slot = cache[&frame];
  if (!slot) slot = std::make_unique<PlainScene>(frame);
  return *slot;
}

// One 16-ray packet per 4x4 pixel block through the pixel centres, over the renderer's
// 16x16 tiles and threads: make_tracer() gives each TBB range a tracer that takes a filled
// packet (range [0, inf), no hit) and returns how many of its lanes hit, so nothing is
// optimised away. Returns the number of rays.
template <class MakeTracer>
double trace_primary_packets(const PinholeCamera& camera, const MakeTracer& make_tracer) {
  const CameraRays cr(camera);
  const int W = camera.width, H = camera.height;
  std::atomic<uint64_t> hits{0};
  tbb::parallel_for(tbb::blocked_range2d<int>(0, (H + 15) / 16, 0, (W + 15) / 16),
                    [&](const auto& r) {
                      auto trace = make_tracer();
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
                                set_packet_ray(rh.ray, i, cr.origin,
                                               cr.direction(x + 0.5f, y + 0.5f), 0xFFFFFFFFu);
                                rh.ray.tnear[i] = 0.0f;
                                rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
                                rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
                                rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
                              }
                              local += trace(valid, rh);
                            }
                      hits += local;
                    });
  benchmark::DoNotOptimize(hits.load());
  return static_cast<double>(W) * H;
}

// The reference: the primary packets through Embree's own hit decisions on the plain
// scene, nothing else.
double bare_primary_rays(const FrameScene& frame, const PinholeCamera& camera) {
  const PlainScene& scene = plain_scene(frame);
  return trace_primary_packets(camera, [&] {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    return [&scene, context](const int* valid, RTCRayHit16& rh) mutable {
      rtcIntersect16(valid, scene.handle(), &context, &rh);
      uint64_t n = 0;
      for (int i = 0; i < 16; ++i) n += valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
      return n;
    };
  });
}

// The same packets through csrd's scene and its exact hit decisions (FrameScene::
// intersect16: grown triangles, csrd's triangle test in the filter, the tie window pass)
// and nothing else: what tracing costs before any shading, so that the renderer's gap to
// the bare loop splits into the price of CPU-independent hits and everything else.
double exact_primary_rays(const FrameScene& frame, const PinholeCamera& camera) {
  return trace_primary_packets(camera, [&] {
    return
        [&frame, query = RayQuery(/*coherent=*/true)](const int* valid, RTCRayHit16& rh) mutable {
          for (int i = 0; i < 16; ++i)
            query.set_range(i, rh.ray.tnear[i], rh.ray.tfar[i], &rh.ray.tnear[i], &rh.ray.tfar[i]);
          frame.intersect16(valid, rh, query);
          uint64_t n = 0;
          for (int i = 0; i < 16; ++i) n += valid[i] && query.best[i].hit;
          return n;
        };
  });
}

void BM_BareEmbreeFpv(benchmark::State& state) {
  const std::vector<View> views = fpv_views();
  for (const View& v : views) plain_scene(*v.frame->scene);  // built outside the timing
  double images = 0, rays = 0;
  size_t k = 0;
  for (auto _ : state) {
    const View& v = views[k++ % views.size()];
    rays += bare_primary_rays(*v.frame->scene, *v.camera);
    images += 1;
  }
  set_rates(state, images, rays);
}
BENCHMARK(BM_BareEmbreeFpv)
    ->Name("render/bare_embree_fpv")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Issue 3's figure: the renderer's ray rate (every ray it traces: primary, shadow, sky
// occlusion) over the bare loop's primary-ray rate, on the same views. Each iteration
// renders one view and runs the bare loop and the exact-hit loop on it, so all three see
// the same machine load.
void BM_RayRateRatio(benchmark::State& state) {
  const std::vector<View> views = fpv_views();
  for (const View& v : views) plain_scene(*v.frame->scene);
  const RenderSettings settings = render_settings();
  double render_rays = 0, bare_rays = 0, exact_rays = 0, render_s = 0, bare_s = 0, exact_s = 0;
  size_t k = 0;
  for (auto _ : state) {
    const View& v = views[k++ % views.size()];
    const auto t0 = Clock::now();
    const RenderedView r = render_view(*v.frame->scene, *v.camera, v.frame->annotation.environment,
                                       settings, pixel_seed(v));
    benchmark::DoNotOptimize(r.rgb.data());
    const auto t1 = Clock::now();
    bare_rays += bare_primary_rays(*v.frame->scene, *v.camera);
    const auto t2 = Clock::now();
    exact_rays += exact_primary_rays(*v.frame->scene, *v.camera);
    const auto t3 = Clock::now();
    render_rays += static_cast<double>(r.rays_traced);
    render_s += std::chrono::duration<double>(t1 - t0).count();
    bare_s += std::chrono::duration<double>(t2 - t1).count();
    exact_s += std::chrono::duration<double>(t3 - t2).count();
  }
  const double render_rate = render_rays / render_s, bare_rate = bare_rays / bare_s;
  const double exact_rate = exact_rays / exact_s;
  state.counters["render_rays/s"] = render_rate;
  state.counters["bare_rays/s"] = bare_rate;
  state.counters["ratio"] = render_rate / bare_rate;
  // ratio = exact_vs_bare * render_vs_exact: the price of CPU-independent hits on the
  // primary rays, times what the renderer spends beyond tracing them.
  state.counters["exact_rays/s"] = exact_rate;
  state.counters["exact_vs_bare"] = exact_rate / bare_rate;
  state.counters["render_vs_exact"] = render_rate / exact_rate;
  state.counters["fpv_images/s"] = static_cast<double>(k) / render_s;
  state.counters["rays/pixel"] =
      render_rays / (static_cast<double>(k) * views[0].camera->width * views[0].camera->height);
}
// Longer than the default so the ratio averages over several views.
BENCHMARK(BM_RayRateRatio)
    ->Name("render/ray_rate_ratio")
    ->MinTime(4.0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// ---- render quality -------------------------------------------------------------------

// The quality guard of the renderer's sampling: the first frame's first first-person view
// and its top view at the dataset's settings against a brute-force reference of the same
// view (64 stratified samples on every pixel, each with its sun shadow ray and 2 sky
// rays, no sky filter); PSNR and SSIM of the 8-bit sRGB images (OpenCV's quality module).
// Both images are written to <speed cache>/quality/ to be looked at.
RenderSettings reference_settings() {
  RenderSettings s;
  s.samples_per_pixel = 64;
  s.sky_samples = 128;
  s.refine_every_pixel = true;
  return s;
}

cv::Mat rgb_mat(const RenderedView& r) {
  cv::Mat rgb(r.height, r.width, CV_8UC3, const_cast<uint8_t*>(r.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void render_quality(benchmark::State& state, const View& v, const std::string& name) {
  static std::map<std::string, RenderedView> references;
  auto& reference = references[name];
  if (reference.rgb.empty())
    reference = render_view(*v.frame->scene, *v.camera, v.frame->annotation.environment,
                            reference_settings(), pixel_seed(v));
  RenderedView r;
  for (auto _ : state) {
    r = render_view(*v.frame->scene, *v.camera, v.frame->annotation.environment, render_settings(),
                    pixel_seed(v));
    benchmark::DoNotOptimize(r.rgb.data());
  }
  const cv::Mat got = rgb_mat(r), want = rgb_mat(reference);
  const cv::Scalar ssim = cv::quality::QualitySSIM::compute(got, want, cv::noArray());
  state.counters["psnr_db"] = cv::PSNR(got, want);
  state.counters["ssim"] = (ssim[0] + ssim[1] + ssim[2]) / 3.0;
  const std::filesystem::path dir = default_cache_dir() / "quality";
  std::filesystem::create_directories(dir);
  write_rgb_image(dir / (name + "_render.png"), r.width, r.height, r.rgb, 95);
  write_rgb_image(dir / (name + "_reference.png"), reference.width, reference.height, reference.rgb,
                  95);
}

void BM_RenderQualityFpv(benchmark::State& state) {
  render_quality(state, fpv_views().front(), "fpv");
}
BENCHMARK(BM_RenderQualityFpv)
    ->Name("render/quality_fpv")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RenderQualityTop(benchmark::State& state) {
  render_quality(state, top_views().front(), "top");
}
BENCHMARK(BM_RenderQualityTop)
    ->Name("render/quality_top")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The first-person views of the first frame, rendered once (Google Benchmark calls a
// benchmark function several times).
const std::vector<RenderedView>& first_frame_views() {
  static const std::vector<RenderedView> views = [] {
    const BuiltFrame& f = speed_data().built.front();
    std::vector<RenderedView> out;
    for (const auto& c : f.annotation.cameras)
      out.push_back(render_view(*f.scene, c.camera, f.annotation.environment, render_settings(),
                                pixel_seed({&f, &c.camera, c.view})));
    return out;
  }();
  return views;
}

// Visible boxes and visible fractions of one view from its id buffer.
void BM_ApplyIdBuffer(benchmark::State& state) {
  const SpeedData& d = speed_data();
  const BuiltFrame& f = d.built.front();
  const std::vector<RenderedView>& rendered = first_frame_views();
  size_t k = 0;
  for (auto _ : state) {
    const size_t i = k++ % rendered.size();
    ViewAnnotation view = f.annotation.views[i];
    apply_id_buffer(view, *f.scene, f.annotation.cameras[i].camera, rendered[i]);
    benchmark::DoNotOptimize(view.annotations.data());
  }
  set_rates(state, static_cast<double>(k), 0);
}
BENCHMARK(BM_ApplyIdBuffer)
    ->Name("render/visible_boxes")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// RGB (the dataset's format), depth EXR and id PNG of one view, as `csrd generate` writes them.
void BM_WriteViewImages(benchmark::State& state) {
  const SpeedData& d = speed_data();
  const RenderedView& r = first_frame_views().front();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("csrd_speed_write_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  size_t k = 0;
  for (auto _ : state) {
    write_view_images(r, dir / ("rgb." + d.config.image_format), dir / "depth.exr", dir / "ids.png",
                      d.config.jpeg_quality);
    ++k;
  }
  std::filesystem::remove_all(dir);
  set_rates(state, static_cast<double>(k), 0);
}
BENCHMARK(BM_WriteViewImages)
    ->Name("render/write_view_images")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One whole frame of `csrd generate` (build, render every view, visible boxes, files,
// checksums, manifest) into a scratch folder.
void BM_GenerateFrame(benchmark::State& state) {
  const SpeedData& d = speed_data();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("csrd_speed_generate_" + std::to_string(::getpid()));
  size_t k = 0;
  for (auto _ : state) {
    const int frame = d.annotations[k++ % d.annotations.size()].frame;
    GenerateOptions options;
    options.out = dir;
    options.frame_range = std::make_pair(frame, frame + 1);
    options.overwrite = true;
    benchmark::DoNotOptimize(generate_dataset(d.config, options).images);
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(static_cast<int64_t>(k));
  state.counters["frames/s"] = benchmark::Counter(k, benchmark::Counter::kIsRate);
  state.counters["images/s"] =
      benchmark::Counter(k * d.images_per_frame(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateFrame)->Name("generate/frame")->Unit(benchmark::kMillisecond)->UseRealTime();

// ---- detection model -----------------------------------------------------------------

void simulate_detections(benchmark::State& state, const DetectorParams& params) {
  const SpeedData& d = speed_data();
  size_t k = 0, people = 0;
  for (auto _ : state) {
    const FrameDetectionResult r = simulate_frame_detections(
        d.annotations[k++ % d.annotations.size()], params, d.manifest.seed);
    people += r.people.size();
    benchmark::DoNotOptimize(r.detections.views.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(k));
  state.counters["frames/s"] = benchmark::Counter(k, benchmark::Counter::kIsRate);
  state.counters["people/s"] = benchmark::Counter(people, benchmark::Counter::kIsRate);
}
void BM_SimulateDetections(benchmark::State& state) {
  simulate_detections(state, speed_data().detector);
}
BENCHMARK(BM_SimulateDetections)
    ->Name("detect/simulate_frame")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// The default model, calibrated against the real detector (recall model, duplicates).
void BM_SimulateDetectionsMovenet(benchmark::State& state) {
  static const DetectorParams movenet = detector_params_for_model("movenet", "csrd_speed");
  simulate_detections(state, movenet);
}
BENCHMARK(BM_SimulateDetectionsMovenet)
    ->Name("detect/simulate_frame_movenet")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
}  // namespace csrd::speed
