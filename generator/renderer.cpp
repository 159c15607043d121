#include "generator/renderer.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/rng.h"
#include "generator/shading.h"

namespace csrd {

namespace {

constexpr int kTile = 16;  // pixels per tile side; a tile is 4x4 packets of 4x4 pixels
constexpr int kTilePixels = kTile * kTile;
constexpr int kMaxSamples = 64;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr uint32_t kSkyKey = 0xFFFFFFFFu;
// Sky occlusion of centre-shaded pixels is averaged over the (2r+1)^2 pixels of the same
// surface within the tile.
constexpr int kSkyFilterRadiusPx = 2;
// Samples pooled by the sky filter face within ~45 deg of each other (a building corner
// does not average its two walls).
constexpr float kSkyFilterMinCos = 0.7f;
// Edge samples pool over 3x3 pixels: each pixel holds several samples, so that is as
// many rays as the centre filter's 5x5, at a third of the cost.
constexpr int kEdgeSkyFilterRadiusPx = 1;

using Vec3f = Eigen::Vector3f;

uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// A pixel's random stream: SplitMix64 from a state derived from (image seed, x, y).
struct PixelRng {
  PixelRng(uint64_t image_key, int x, int y)
      : state(mix64(image_key +
                    mix64((static_cast<uint64_t>(y) << 32) | static_cast<uint32_t>(x)))) {}
  float next() {
    state += 0x9e3779b97f4a7c15ull;
    return static_cast<float>(mix64(state) >> 40) * (1.0f / 16777216.0f);  // [0, 1)
  }
  uint64_t state;
};

// What pass 1 keeps of the centre ray of every pixel.
struct CentreHit {
  float t = kInf;
  uint32_t key = kSkyKey;  // object and material: neighbours with other keys are edges
  unsigned inst = 0, geom = 0, prim = 0;
  float u = 0, v = 0;
  Vec3f p = Vec3f::Zero();   // hit point, world
  Vec3f ng = Vec3f::Zero();  // unit geometric normal facing the ray
  uint8_t sun = 0;           // sun visible
};

struct Surface {
  Vec3f ns;  // shading normal facing the ray
  Rgb albedo;
};

// Unit geometric normal facing the ray; degenerate triangles (zero area) face it head-on.
[[gnu::always_inline]] inline Vec3f facing_normal(Vec3f n, const Vec3f& dir) {
  const float len = n.norm();
  if (!(len > 1e-20f) || !std::isfinite(len)) return -dir;
  n /= len;
  return n.dot(dir) > 0.0f ? Vec3f(-n) : n;
}

float offset_for(float t) { return 5e-4f + 2e-5f * t; }  // self-intersection offset, m

const Material& material_of(const TriangleMesh& mesh, unsigned prim, uint16_t* index = nullptr) {
  static const Material kDefault;
  if (mesh.triangle_material.empty() || mesh.materials.empty()) {
    if (index) *index = 0;
    return kDefault;
  }
  const uint16_t m = mesh.triangle_material[prim];
  if (index) *index = m;
  return mesh.materials[m];
}

uint32_t key_of(unsigned inst, unsigned geom, uint16_t material) {
  const uint32_t object = (inst == RTC_INVALID_GEOMETRY_ID ? 0x8000u : 0u) | (geom & 0x7fffu);
  return (object << 16) | material;
}

Surface eval_surface(const FrameScene& scene, unsigned inst, unsigned geom, unsigned prim, float bu,
                     float bv, const Vec3f& p, const Vec3f& ng, const Vec3f& dir, float t,
                     float pixel_angle) {
  const TriangleMesh& mesh = scene.mesh_of(inst, geom);
  const uint32_t i0 = mesh.indices[3 * prim], i1 = mesh.indices[3 * prim + 1],
                 i2 = mesh.indices[3 * prim + 2];
  const float w0 = 1.0f - bu - bv;
  Surface s;
  if (!mesh.normals.empty()) {
    s.ns = w0 * mesh.normals[i0] + bu * mesh.normals[i1] + bv * mesh.normals[i2];
    const float len = s.ns.norm();
    s.ns = len > 1e-12f ? Vec3f(s.ns / len) : ng;
    if (s.ns.dot(dir) > 0.0f) s.ns = -s.ns;
  } else {
    s.ns = ng;
  }
  // The pixel's footprint on the surface is an ellipse: its short axis (t * pixel angle)
  // across the view direction, its long one (that / cos) along it. Patterns are filtered
  // by its extent along u and along v, so lines across the view direction on an oblique
  // surface are filtered by the long axis.
  const float cos_view = std::max(0.02f, std::abs(ng.dot(dir)));
  const float across = t * pixel_angle, along = across / cos_view;
  Vec3f in_plane = dir - dir.dot(ng) * ng;  // the view direction on the surface
  const float in_plane_len = in_plane.norm();
  const bool head_on = in_plane_len < 1e-6f;
  if (!head_on) in_plane /= in_plane_len;
  const Vec3f side = ng.cross(in_plane);
  // d(uv)/d(position) on the surface, one row per uv axis.
  Eigen::Matrix<float, 2, 3> uv_from_world;
  Eigen::Vector2f uv;
  bool isotropic = head_on;
  if (!mesh.uvs.empty()) {
    uv = w0 * mesh.uvs[i0] + bu * mesh.uvs[i1] + bv * mesh.uvs[i2];
    // The triangle's affine uv map: edges map to their uv differences, the normal to 0.
    Eigen::Matrix3f edges;
    edges << mesh.positions[i1] - mesh.positions[i0], mesh.positions[i2] - mesh.positions[i0], ng;
    Eigen::Matrix<float, 2, 3> uv_edges;
    uv_edges << mesh.uvs[i1] - mesh.uvs[i0], mesh.uvs[i2] - mesh.uvs[i0], Eigen::Vector2f::Zero();
    const float det = edges.determinant();
    if (std::abs(det) > 1e-12f) {
      uv_from_world = uv_edges * edges.inverse();
    } else {
      isotropic = true;
    }
  } else {
    const bool ground = std::abs(ng.z()) > 0.7f;
    uv_from_world.row(0) =
        ground ? Eigen::RowVector3f(1, 0, 0) : Eigen::RowVector3f(-ng.y(), ng.x(), 0);
    uv_from_world.row(1) = ground ? Eigen::RowVector3f(0, 1, 0) : Eigen::RowVector3f(0, 0, 1);
    uv = ground ? Eigen::Vector2f(p.x(), p.y())
                : Eigen::Vector2f(p.x() * -ng.y() + p.y() * ng.x(), p.z());
  }
  const Material& material = material_of(mesh, prim);
  if (isotropic) {
    s.albedo = pattern_albedo(material, uv, t * pixel_angle / std::sqrt(cos_view));
    return s;
  }
  const Eigen::Vector2f a = uv_from_world * (along * in_plane), c = uv_from_world * (across * side);
  // Square roots of sums of squares, not std::hypot: libm's may differ between CPUs.
  const Eigen::Vector2f extent(std::sqrt(a.x() * a.x() + c.x() * c.x()),
                               std::sqrt(a.y() * a.y() + c.y() * c.y()));
  s.albedo = pattern_albedo(material, uv, extent);
  return s;
}

// Orthonormal basis around a unit normal (Duff et al. 2017).
[[gnu::always_inline]] inline void basis(const Vec3f& n, Vec3f& b1, Vec3f& b2) {
  const float sign = std::copysign(1.0f, n.z());
  const float a = -1.0f / (sign + n.z());
  const float b = n.x() * n.y() * a;
  b1 = Vec3f(1.0f + sign * n.x() * n.x() * a, sign * b, -sign * n.x());
  b2 = Vec3f(b, sign + n.y() * n.y() * a, -n.y());
}

// Cosine-weighted direction around n; k of count strata in azimuth.
// cos/sin of 1024 azimuths: sky-occlusion directions do not need finer azimuths, and
// libm's sincos was a visible share of the shading time.
struct AzimuthTable {
  static constexpr int kSize = 1024;
  std::array<float, kSize> c, s;
  AzimuthTable() {
    for (int i = 0; i < kSize; ++i) {
      const double phi = 2.0 * kPi * (i + 0.5) / kSize;
      c[i] = static_cast<float>(std::cos(phi));
      s[i] = static_cast<float>(std::sin(phi));
    }
  }
};

const AzimuthTable kAzimuths;  // namespace scope: no static-init guard per call

// x / n for a stratum count n. When n is a power of two, 1/n is exact and x * (1/n) is
// the same correctly rounded quotient, without the division's latency.
[[gnu::always_inline]] inline float divide_by_count(float x, int n) {
  return (n & (n - 1)) == 0 ? x * (1.0f / static_cast<float>(n)) : x / static_cast<float>(n);
}

// Cosine-weighted direction around n with basis (b1, b2); k of count strata in azimuth.
[[gnu::always_inline]] inline Vec3f cosine_direction(const Vec3f& n, const Vec3f& b1,
                                                     const Vec3f& b2, int k, int count,
                                                     PixelRng& rng) {
  const AzimuthTable& table = kAzimuths;
  const int a =
      std::min(AzimuthTable::kSize - 1,
               static_cast<int>(divide_by_count(k + rng.next(), count) * AzimuthTable::kSize));
  const float r2 = rng.next();
  const float r = std::sqrt(r2);
  return (r * table.c[a]) * b1 + (r * table.s[a]) * b2 + std::sqrt(1.0f - r2) * n;
}

[[gnu::always_inline]] inline Vec3f cosine_direction(const Vec3f& n, int k, int count,
                                                     PixelRng& rng) {
  Vec3f b1, b2;
  basis(n, b1, b2);
  return cosine_direction(n, b1, b2, k, count, rng);
}

struct RayRec {
  Vec3f o, d;
  float tfar;
  int sample;  // index of the sample this ray belongs to
};

// Occlusion rays queued straight into 16-ray packets (no per-ray record to transpose
// later); ray i is lane i % 16 of packet i / 16, so batching is the order of push().
class OcclusionQueue {
 public:
  void clear() { n_ = 0; }
  size_t size() const { return n_; }
  int tag(size_t i) const { return tag_[i]; }  // what ray i belongs to (sample, pixel)
  void push(const Vec3f& o, const Vec3f& d, float tfar, int tag) {
    const size_t lane = n_ % 16, packet = n_ / 16;
    if (lane == 0 && packet == packets_.size()) packets_.emplace_back();
    RTCRay16& r = packets_[packet];
    r.org_x[lane] = o.x();
    r.org_y[lane] = o.y();
    r.org_z[lane] = o.z();
    r.dir_x[lane] = d.x();
    r.dir_y[lane] = d.y();
    r.dir_z[lane] = d.z();
    r.tfar[lane] = tfar;
    if (tag_.size() <= n_) tag_.resize(n_ + 1);
    tag_[n_++] = tag;
  }
  Vec3f direction(size_t i) const {
    const RTCRay16& r = packets_[i / 16];
    return Vec3f(r.dir_x[i % 16], r.dir_y[i % 16], r.dir_z[i % 16]);
  }
  void set_direction(size_t i, const Vec3f& d) {
    RTCRay16& r = packets_[i / 16];
    r.dir_x[i % 16] = d.x();
    r.dir_y[i % 16] = d.y();
    r.dir_z[i % 16] = d.z();
  }
  // Traces every queued ray; afterwards blocked(i) tells whether ray i is occluded.
  void trace(const FrameScene& scene) {
    // Incoherent on purpose: rtcOccluded16 with the COHERENT flag through the city
    // instance never returns (Embree 3.13.5).
    RayQuery query(false);
    for (size_t base = 0; base < n_; base += 16) {
      RTCRay16& r = packets_[base / 16];
      alignas(64) int valid[16];
      for (int i = 0; i < 16; ++i) {
        const bool on = base + i < n_;
        valid[i] = on ? -1 : 0;
        if (!on) {  // idle lanes repeat lane 0
          r.org_x[i] = r.org_x[0];
          r.org_y[i] = r.org_y[0];
          r.org_z[i] = r.org_z[0];
          r.dir_x[i] = r.dir_x[0];
          r.dir_y[i] = r.dir_y[0];
          r.dir_z[i] = r.dir_z[0];
          r.tfar[i] = r.tfar[0];
        }
        query.set_range(i, 0.0f, r.tfar[i], &r.tnear[i], &r.tfar[i]);
        r.time[i] = 0.0f;
        r.mask[i] = 0xFFFFFFFFu;
        r.id[i] = i;
        r.flags[i] = 0;
      }
      scene.occluded16(valid, r, query);
    }
  }
  bool blocked(size_t i) const { return packets_[i / 16].tfar[i % 16] < 0.0f; }

 private:
  std::vector<RTCRay16> packets_;
  std::vector<int> tag_;
  size_t n_ = 0;
};

// Fills a 16-ray packet with camera rays through the given image points.
void fill_camera_packet(RTCRayHit16& rh, RayQuery& query, int* valid, const CameraRays& rays,
                        const float* u, const float* v, const bool* on, unsigned mask) {
  for (int i = 0; i < 16; ++i) {
    valid[i] = on[i] ? -1 : 0;
    set_packet_ray(rh.ray, i, rays.origin, rays.direction(u[i], v[i]), mask);
    query.set_range(i, 0.0f, kInf, &rh.ray.tnear[i], &rh.ray.tfar[i]);
  }
}

// Traces the centre rays of the 4x4 pixel block at (x0, y0).
void trace_centre_block(const FrameScene& scene, const CameraRays& rays, int x0, int y0, int width,
                        int height, unsigned mask, RTCRayHit16& rh, RayQuery& query, bool* on) {
  alignas(64) int valid[16];
  float u[16], v[16];
  for (int i = 0; i < 16; ++i) {
    const int x = x0 + (i & 3), y = y0 + (i >> 2);
    on[i] = x < width && y < height;
    u[i] = static_cast<float>(x) + 0.5f;
    v[i] = static_cast<float>(y) + 0.5f;
  }
  fill_camera_packet(rh, query, valid, rays, u, v, on, mask);
  scene.intersect16(valid, rh, query);
}

int num_tiles(int n) { return (n + kTile - 1) / kTile; }

// One shading sample: a surface point (or sky) with its light terms.
struct Sample {
  int slot = 0;  // pixel within the tile
  bool hit = false;
  Rgb colour = Rgb::Zero();  // sky radiance when !hit
  Rgb albedo = Rgb::Zero();
  Vec3f ns = Vec3f::UnitZ();
  float t = 0.0f;
  float sun_cos = 0.0f;  // max(0, ns . to_sun) when the shadow ray is free
  uint8_t sun = 0;
  float ao = 0.0f;  // free sky-occlusion rays
  int ao_rays = 0;
  uint32_t key = kSkyKey;    // surface (object, material), for the sky filter
  float sky_visible = 1.0f;  // edge samples: filtered over their pixel's neighbourhood
};

struct TileScratch {
  std::vector<Sample> samples;
  std::vector<RayRec> primary;
  OcclusionQueue shadow, sky;
};

// Neighbouring centre hits whose normals are further apart than this (~11.5 degrees)
// lie on either side of a crease.
constexpr float kCreaseMinCos = 0.98f;
// A neighbour's hit further off this hit's plane than kPlaneGapM + kPlaneGapPerM * t
// lies on another surface (t: this hit's range, m).
constexpr float kPlaneGapM = 0.005f;
constexpr float kPlaneGapPerM = 0.002f;

// True when two neighbouring centre hits belong to different surfaces (object,
// material, plane) or lighting (sun visibility): the pixels between them need AA.
[[gnu::always_inline]] inline bool differs(const CentreHit& a, const CentreHit& b) {
  if (a.key != b.key) return true;
  if (a.key == kSkyKey) return false;
  if (a.sun != b.sun) return true;
  if (a.ng.dot(b.ng) < kCreaseMinCos) return true;
  return std::abs(a.ng.dot(b.p - a.p)) > kPlaneGapM + kPlaneGapPerM * a.t;
}

}  // namespace

CameraRays::CameraRays(const PinholeCamera& camera) {
  origin = camera.position_in_world().cast<float>();
  const Mat3 world_from_pixel_d = camera.cam_from_world.linear().transpose() * camera.K.inverse();
  world_from_pixel = world_from_pixel_d.cast<float>();
}

void trace_centre_ids(const FrameScene& scene, const PinholeCamera& camera, int x0, int y0, int x1,
                      int y1, unsigned mask, std::vector<uint16_t>& ids) {
  x0 = std::max(0, x0), y0 = std::max(0, y0);
  x1 = std::min(camera.width, x1), y1 = std::min(camera.height, y1);
  const int w = std::max(0, x1 - x0), h = std::max(0, y1 - y0);
  ids.assign(static_cast<size_t>(w) * h, 0);
  const CameraRays rays(camera);
  for (int by = y0; by < y1; by += 4)
    for (int bx = x0; bx < x1; bx += 4) {
      RTCRayHit16 rh;
      RayQuery query(true);
      bool on[16];
      trace_centre_block(scene, rays, bx, by, x1, y1, mask, rh, query, on);
      for (int i = 0; i < 16; ++i) {
        const ExactHit& hit = query.best[i];
        if (!on[i] || !hit.hit) continue;
        const int x = bx + (i & 3) - x0, y = by + (i >> 2) - y0;
        ids[static_cast<size_t>(y) * w + x] =
            static_cast<uint16_t>(scene.subject_of(hit.inst, hit.geom));
      }
    }
  check_embree("tracing id rays");
}

namespace {

// What every pass of one view reads.
struct ViewContext {
  const FrameScene& scene;
  const RenderSettings& settings;
  CameraRays rays;
  SunSky sky;
  int width, height;
  float pixel_angle;   // radians per pixel at the image centre
  uint64_t image_key;  // root of every pixel's random stream
  int spp;             // refinement samples per edge pixel
  int sky_n;           // sky rays per centre-shaded pixel
  int sky_per_sample;  // sky rays per refinement sample
  CentreHit* centre;   // pass 1's hits, one per pixel
  RenderedView& out;
};

// One 16x16 tile of pass 2: which pixels are edges, their samples (slot = pixel within
// the tile; first/n_samples index `samples`) and the rays they queue.
struct TileContext {
  int x0, y0, x1, y1;
  std::array<uint8_t, kTilePixels> edge{};
  std::array<int, kTilePixels> first{}, n_samples{};
  std::array<uint32_t, kTilePixels> key;         // centre-hit keys, for the sky filter
  std::array<float, kTilePixels> sky_visible{};  // filtered, centre-shaded pixels
  TileScratch& scratch;
  size_t first_refined_sky = 0;  // sky rays queued from here on belong to refinement samples
  uint64_t rays = 0;
  int slot(int x, int y) const { return (y - y0) * kTile + (x - x0); }
};

// Pass 1 over one tile: the centre ray of every pixel (ids, depth, the centre hit) and,
// when shading, its sun shadow ray.
void trace_centres(const ViewContext& v, int tx, int ty, OcclusionQueue& shadow, uint64_t& rays) {
  const int W = v.width, H = v.height;
  const bool shade = v.settings.shade;
  const Vec3f& to_sun = v.sky.to_sun;
  shadow.clear();
  for (int by = ty * kTile; by < std::min(H, (ty + 1) * kTile); by += 4)
    for (int bx = tx * kTile; bx < std::min(W, (tx + 1) * kTile); bx += 4) {
      RTCRayHit16 rh;
      RayQuery query(true);
      bool on[16];
      trace_centre_block(v.scene, v.rays, bx, by, W, H, 0xFFFFFFFFu, rh, query, on);
      for (int i = 0; i < 16; ++i) {
        if (!on[i]) continue;
        ++rays;
        const size_t pix = static_cast<size_t>(by + (i >> 2)) * W + bx + (i & 3);
        const ExactHit& hit = query.best[i];
        if (!hit.hit) {
          if (shade) v.centre[pix] = CentreHit();
          continue;
        }
        CentreHit scratch_hit;
        CentreHit& c = shade ? v.centre[pix] : scratch_hit;
        const Vec3f d(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]);
        c.inst = hit.inst;
        c.geom = hit.geom;
        c.prim = hit.prim;
        c.t = static_cast<float>(hit.t);
        c.u = hit.u;
        c.v = hit.v;
        c.p = v.rays.origin + c.t * d;
        c.ng = facing_normal(hit.geometric_normal, d);
        uint16_t material = 0;
        material_of(v.scene.mesh_of(c.inst, c.geom), c.prim, &material);
        c.key = key_of(c.inst, c.geom, material);
        c.sun = 0;
        v.out.depth[pix] = c.t;
        v.out.ids[pix] = static_cast<uint16_t>(v.scene.subject_of(c.inst, c.geom));
        if (!shade || c.ng.dot(to_sun) <= 0.0f) continue;
        shadow.push(c.p + offset_for(c.t) * c.ng, to_sun, kInf, static_cast<int>(pix));
      }
    }
  // The tile's sun shadow rays in full packets.
  shadow.trace(v.scene);
  for (size_t i = 0; i < shadow.size(); ++i)
    v.centre[static_cast<size_t>(shadow.tag(i))].sun = !shadow.blocked(i);
  rays += shadow.size();
}

// Edge classification: a pixel whose centre hit differs from a 4-neighbour's is refined
// (when there is more than one sample per pixel).
void classify_edges(const ViewContext& v, TileContext& tile) {
  const int W = v.width, H = v.height;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const int slot = tile.slot(x, y);
      const CentreHit* c = &v.centre[static_cast<size_t>(y) * W + x];
      tile.key[slot] = c->key;
      const bool e = (x > 0 && differs(*c, c[-1])) || (x + 1 < W && differs(*c, c[1])) ||
                     (y > 0 && differs(*c, c[-W])) || (y + 1 < H && differs(*c, c[W]));
      tile.edge[slot] = (e || v.settings.refine_every_pixel) && v.spp > 1;
    }
}

// The samples of every pixel: the centre hit, shaded here with its sky rays queued, or
// on edges `spp` Latin-hypercube sub-pixel rays queued for refinement.
void queue_samples(const ViewContext& v, TileContext& tile) {
  auto& samples = tile.scratch.samples;
  const Vec3f& to_sun = v.sky.to_sun;
  const float radius = v.settings.sky_occlusion_radius_m;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const int slot = tile.slot(x, y);
      const CentreHit& c = v.centre[static_cast<size_t>(y) * v.width + x];
      PixelRng rng(v.image_key, x, y);
      tile.first[slot] = static_cast<int>(samples.size());
      if (!tile.edge[slot]) {
        Sample s;
        s.slot = slot;
        if (c.key == kSkyKey) {
          s.colour = sky_radiance(v.sky, v.rays.direction(x + 0.5f, y + 0.5f));
        } else {
          const Vec3f d = (c.p - v.rays.origin).normalized();
          const Surface surf = eval_surface(v.scene, c.inst, c.geom, c.prim, c.u, c.v, c.p, c.ng, d,
                                            c.t, v.pixel_angle);
          s.hit = true;
          s.key = c.key;
          s.albedo = surf.albedo;
          s.ns = surf.ns;
          s.t = c.t;
          s.sun = c.sun;
          s.sun_cos = std::max(0.0f, surf.ns.dot(to_sun));
          const Vec3f o = c.p + offset_for(c.t) * c.ng;
          Vec3f b1, b2;
          basis(c.ng, b1, b2);
          // Azimuth strata interleaved over 2x2 pixels: the sky filter's neighbourhood
          // sees every stratum.
          const int cell = (x & 1) | ((y & 1) << 1);
          for (int k = 0; k < v.sky_n; ++k)
            tile.scratch.sky.push(o, cosine_direction(c.ng, b1, b2, 4 * k + cell, 4 * v.sky_n, rng),
                                  radius, static_cast<int>(samples.size()));
        }
        samples.push_back(s);
        tile.n_samples[slot] = 1;
        continue;
      }
      std::array<int, kMaxSamples> perm;
      for (int i = 0; i < v.spp; ++i) perm[i] = i;
      for (int i = v.spp - 1; i > 0; --i)
        std::swap(perm[i], perm[std::min(i, static_cast<int>(rng.next() * (i + 1)))]);
      for (int i = 0; i < v.spp; ++i) {
        const float u = x + divide_by_count(perm[i] + rng.next(), v.spp);
        const float w = y + divide_by_count(i + rng.next(), v.spp);
        Sample s;
        s.slot = slot;
        tile.scratch.primary.push_back(
            {v.rays.origin, v.rays.direction(u, w), kInf, static_cast<int>(samples.size())});
        samples.push_back(s);
      }
      tile.n_samples[slot] = v.spp;
    }
}

// Refinement samples: their camera rays (coherent packets: they leave the camera through
// one tile), shading, and their shadow and sky rays queued.
void trace_refinement_samples(const ViewContext& v, TileContext& tile) {
  auto& primary = tile.scratch.primary;
  auto& samples = tile.scratch.samples;
  const Vec3f& to_sun = v.sky.to_sun;
  const float radius = v.settings.sky_occlusion_radius_m;
  tile.first_refined_sky = tile.scratch.sky.size();
  for (size_t base = 0; base < primary.size(); base += 16) {
    RTCRayHit16 rh;
    RayQuery query(true);
    alignas(64) int valid[16];
    for (int i = 0; i < 16; ++i) {
      const bool on = base + i < primary.size();
      valid[i] = on ? -1 : 0;
      const RayRec& rr = primary[on ? base + i : base];
      set_packet_ray(rh.ray, i, rr.o, rr.d, 0xFFFFFFFFu);
      query.set_range(i, 0.0f, kInf, &rh.ray.tnear[i], &rh.ray.tfar[i]);
    }
    v.scene.intersect16(valid, rh, query);
    for (int i = 0; i < 16 && base + i < primary.size(); ++i) {
      const RayRec& rr = primary[base + i];
      Sample& s = samples[rr.sample];
      const ExactHit& hit = query.best[i];
      ++tile.rays;
      if (!hit.hit) {
        s.colour = sky_radiance(v.sky, rr.d);
        continue;
      }
      s.hit = true;
      s.t = static_cast<float>(hit.t);
      uint16_t material = 0;
      material_of(v.scene.mesh_of(hit.inst, hit.geom), hit.prim, &material);
      s.key = key_of(hit.inst, hit.geom, material);
      const Vec3f p = rr.o + s.t * rr.d;
      const Vec3f ng = facing_normal(hit.geometric_normal, rr.d);
      const Surface surf = eval_surface(v.scene, hit.inst, hit.geom, hit.prim, hit.u, hit.v, p, ng,
                                        rr.d, s.t, v.pixel_angle);
      s.albedo = surf.albedo;
      s.ns = surf.ns;
      s.sun_cos = std::max(0.0f, surf.ns.dot(to_sun));
      // Sky rays carry ng until their directions are drawn in trace_occlusion.
      const Vec3f o = p + offset_for(s.t) * ng;
      if (ng.dot(to_sun) > 0.0f) tile.scratch.shadow.push(o, to_sun, kInf, rr.sample);
      for (int k = 0; k < v.sky_per_sample; ++k) tile.scratch.sky.push(o, ng, radius, rr.sample);
    }
  }
}

// Sun shadow rays of refinement samples and every sky-occlusion ray of the tile.
void trace_occlusion(const ViewContext& v, TileContext& tile) {
  auto& samples = tile.scratch.samples;
  auto& shadow = tile.scratch.shadow;
  auto& sky = tile.scratch.sky;
  // Sky directions of refinement samples, drawn per pixel in sample order so that the
  // stream does not depend on how rays were batched.
  int last_pixel_slot = -1;
  PixelRng rng(0, 0, 0);
  for (size_t i = tile.first_refined_sky; i < sky.size(); ++i) {
    const Sample& s = samples[sky.tag(i)];
    if (s.slot != last_pixel_slot) {
      const int x = tile.x0 + s.slot % kTile, y = tile.y0 + s.slot / kTile;
      rng = PixelRng(v.image_key ^ 0x5ca1ab1eull, x, y);
      last_pixel_slot = s.slot;
    }
    const int k = sky.tag(i) - tile.first[s.slot];
    sky.set_direction(i, cosine_direction(sky.direction(i), k, tile.n_samples[s.slot], rng));
  }
  shadow.trace(v.scene);
  for (size_t i = 0; i < shadow.size(); ++i) samples[shadow.tag(i)].sun = !shadow.blocked(i);
  sky.trace(v.scene);
  for (size_t i = 0; i < sky.size(); ++i) {
    Sample& s = samples[sky.tag(i)];
    s.ao += sky.blocked(i) ? 0.0f : 1.0f;
    s.ao_rays += 1;
  }
  tile.rays += shadow.size() + sky.size();
}

// Sky visibility of centre-shaded pixels, averaged over the pixels of the same surface
// within kSkyFilterRadiusPx in the tile (a cheap, edge-aware denoise).
void filter_sky_occlusion(const ViewContext& v, TileContext& tile) {
  auto& samples = tile.scratch.samples;
  std::array<float, kTilePixels> raw{};
  for (int slot = 0; slot < kTilePixels; ++slot) {
    if (tile.n_samples[slot] != 1) continue;
    const Sample& s = samples[tile.first[slot]];
    raw[slot] = s.ao_rays ? s.ao / s.ao_rays : 1.0f;
  }
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const int slot = tile.slot(x, y);
      if (tile.edge[slot] || !samples[tile.first[slot]].hit) continue;
      const uint32_t key = tile.key[slot];
      float sum = 0.0f;
      int n = 0;
      const int xa = std::max(tile.x0, x - kSkyFilterRadiusPx);
      const int xb = std::min(tile.x1 - 1, x + kSkyFilterRadiusPx);
      const int ya = std::max(tile.y0, y - kSkyFilterRadiusPx);
      const int yb = std::min(tile.y1 - 1, y + kSkyFilterRadiusPx);
      for (int yy = ya; yy <= yb; ++yy)
        for (int xx = xa; xx <= xb; ++xx) {
          const int s2 = tile.slot(xx, yy);
          // Non-edge neighbours with the same key lie on the same surface.
          if (tile.edge[s2] || tile.key[s2] != key) continue;
          sum += raw[s2];
          ++n;
        }
      tile.sky_visible[slot] = n ? sum / n : raw[slot];
    }
  // Edge samples (most pixels of a person: their neighbouring centre hits differ in normal)
  // pool the sky rays of every sample of the same surface and orientation within the
  // window, as centre-shaded pixels do. The brute-force reference keeps its own rays.
  if (v.settings.refine_every_pixel) return;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const int slot = tile.slot(x, y);
      if (!tile.edge[slot]) continue;
      const int xa = std::max(tile.x0, x - kEdgeSkyFilterRadiusPx);
      const int xb = std::min(tile.x1 - 1, x + kEdgeSkyFilterRadiusPx);
      const int ya = std::max(tile.y0, y - kEdgeSkyFilterRadiusPx);
      const int yb = std::min(tile.y1 - 1, y + kEdgeSkyFilterRadiusPx);
      for (int k = 0; k < tile.n_samples[slot]; ++k) {
        Sample& s = samples[tile.first[slot] + k];
        if (!s.hit) continue;
        float free = 0.0f;
        int rays = 0;
        for (int yy = ya; yy <= yb; ++yy)
          for (int xx = xa; xx <= xb; ++xx) {
            const int s2 = tile.slot(xx, yy);
            for (int j = 0; j < tile.n_samples[s2]; ++j) {
              const Sample& o = samples[tile.first[s2] + j];
              if (!o.hit || o.key != s.key || o.ns.dot(s.ns) < kSkyFilterMinCos) continue;
              free += o.ao;
              rays += o.ao_rays;
            }
          }
        s.sky_visible = rays ? free / rays : 1.0f;
      }
    }
}

// Each pixel's samples lit (sun, occluded sky), hazed, averaged and encoded as sRGB.
void compose(const ViewContext& v, const TileContext& tile) {
  const auto& samples = tile.scratch.samples;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const int slot = tile.slot(x, y);
      Rgb sum = Rgb::Zero();
      for (int k = 0; k < tile.n_samples[slot]; ++k) {
        const Sample& s = samples[tile.first[slot] + k];
        if (!s.hit) {
          sum += s.colour;
          continue;
        }
        const float a = !tile.edge[slot]                ? tile.sky_visible[slot]
                        : v.settings.refine_every_pixel ? (s.ao_rays ? s.ao / s.ao_rays : 1.0f)
                                                        : s.sky_visible;
        const Rgb light = (s.sun ? s.sun_cos : 0.0f) * v.sky.sun_irradiance +
                          a * hemisphere_irradiance(v.sky, s.ns);
        sum += apply_haze(v.sky, s.albedo.cwiseProduct(light), s.t);
      }
      if (tile.n_samples[slot] > 1) sum /= static_cast<float>(tile.n_samples[slot]);  // x / 1 == x
      uint8_t* px = &v.out.rgb[3 * (static_cast<size_t>(y) * v.width + x)];
      for (int ch = 0; ch < 3; ++ch) px[ch] = linear_to_srgb8(sum[ch]);
    }
}

}  // namespace

RenderedView render_view(const FrameScene& scene, const PinholeCamera& camera,
                         const Environment& env, const RenderSettings& settings,
                         uint64_t pixel_seed) {
  if (camera.width <= 0 || camera.height <= 0)
    throw InputError("render settings", "width/height", "the camera has an empty image");
  if (settings.samples_per_pixel < 1 || settings.samples_per_pixel > kMaxSamples)
    throw InputError("render settings", "samples_per_pixel",
                     "must be in [1, 64], got " + std::to_string(settings.samples_per_pixel));
  for (const auto& person : scene.people())
    CSRD_CHECK(person.subject_id > 0 && person.subject_id <= 0xFFFF, "subject id out of 16 bits");

  const int W = camera.width, H = camera.height;
  const size_t n_pixels = static_cast<size_t>(W) * H;
  RenderedView out;
  out.width = W;
  out.height = H;
  out.depth.assign(n_pixels, kInf);
  out.ids.assign(n_pixels, 0);
  if (settings.shade) out.rgb.assign(3 * n_pixels, 0);

  // The centre hits of the last image, kept per calling thread: allocating and
  // zeroing ~40 MB per image cost more than tracing it. Pass 1 overwrites every entry.
  thread_local std::vector<CentreHit> centre_buffer;
  if (settings.shade && centre_buffer.size() < n_pixels) centre_buffer.resize(n_pixels);
  const int spp = settings.samples_per_pixel;
  const int sky_n = std::max(0, settings.sky_samples);
  const ViewContext view{scene,
                         settings,
                         CameraRays(camera),
                         make_sun_sky(env),
                         W,
                         H,
                         static_cast<float>(1.0 / camera.K(0, 0)),
                         hash_keys({pixel_seed, kRenderStream}),
                         spp,
                         sky_n,
                         sky_n == 0 ? 0 : std::max(1, (sky_n + spp - 1) / spp),
                         centre_buffer.data(),
                         out};
  std::atomic<uint64_t> ray_count{0};
  const tbb::blocked_range2d<int> tiles(0, num_tiles(H), 0, num_tiles(W));

  // isolate: while waiting, this thread must not pick up another render_view of an
  // outer parallel loop (it would share the thread-local centre buffer).
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(tiles, [&](const auto& r) {
      thread_local OcclusionQueue shadow;
      uint64_t rays = 0;
      for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
        for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx)
          trace_centres(view, tx, ty, shadow, rays);
      ray_count += rays;
    });
  });
  check_embree("tracing primary rays");
  if (!settings.shade) {
    out.rays_traced = ray_count;
    return out;
  }

  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(tiles, [&](const auto& r) {
      thread_local TileScratch scratch;
      uint64_t rays = 0;
      for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
        for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx) {
          TileContext tile{tx * kTile,
                           ty * kTile,
                           std::min(W, (tx + 1) * kTile),
                           std::min(H, (ty + 1) * kTile),
                           {},
                           {},
                           {},
                           {},
                           {},
                           scratch};
          scratch.samples.clear();
          scratch.primary.clear();
          scratch.shadow.clear();
          scratch.sky.clear();
          classify_edges(view, tile);
          queue_samples(view, tile);
          trace_refinement_samples(view, tile);
          trace_occlusion(view, tile);
          filter_sky_occlusion(view, tile);
          compose(view, tile);
          rays += tile.rays;
        }
      ray_count += rays;
    });
  });
  check_embree("shading");
  out.rays_traced = ray_count;
  return out;
}

}  // namespace csrd
