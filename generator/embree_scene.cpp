#include "generator/embree_scene.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <tuple>

#include "core/error.h"
#include "generator/triangle_hit.h"

namespace csrd {

namespace {
thread_local std::string embree_error_message;

// Far above any Embree kernel's rounding (~1e-5 m at 100 m from the ray origin in
// float), far below anything an image resolves.
constexpr double kCandidateMarginM = 1e-3;
constexpr float kRangeSlack = 1e-3f;

void on_embree_error(void*, RTCError code, const char* message) {
  embree_error_message =
      "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
}
}  // namespace

RTCDevice embree_device() {
  static RTCDevice device = [] {
    // CSRD_EMBREE_CONFIG (e.g. "isa=sse4.2") picks Embree's kernels; the dataset bytes do
    // not depend on it (triangle_hit.h), which the determinism test checks ISA by ISA.
    const char* config = std::getenv("CSRD_EMBREE_CONFIG");
    RTCDevice d = rtcNewDevice(config && *config ? config : nullptr);
    if (!d)
      throw std::runtime_error(
          std::string("cannot create the Embree device") +
          (config && *config ? std::string(" with CSRD_EMBREE_CONFIG=") + config : std::string()));
    rtcSetDeviceErrorFunction(d, on_embree_error, nullptr);
    return d;
  }();
  return device;
}

void check_embree(const char* what) {
  if (!embree_error_message.empty()) {
    std::string m = std::move(embree_error_message);
    embree_error_message.clear();
    throw std::runtime_error(std::string(what) + ": " + m);
  }
}

RayQuery::RayQuery(bool coherent) {
  rtcInitIntersectContext(&context);
  context.flags =
      coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
}

void RayQuery::set_range(int lane, float t_near, float t_far, float* embree_tnear,
                         float* embree_tfar) {
  tnear[lane] = t_near;
  tfar[lane] = t_far;
  best[lane] = ExactHit();
  *embree_tnear = std::max(0.0f, t_near * (1.0f - kRangeSlack) - kRangeSlack);
  *embree_tfar = t_far * (1.0f + kRangeSlack) + kRangeSlack;  // inf stays inf
}

namespace {

// The query lane of candidate i of a filter call (ray id = lane).
unsigned lane_of(const RTCFilterFunctionNArguments* args, unsigned i) {
  const unsigned lane = RTCRayN_id(args->ray, args->N, i);
  CSRD_CHECK(lane < 16, "ray id is not a lane");
  return lane;
}

// Candidate i of a filter call, decided by csrd within its lane's range.
TriangleHit decide(const RTCFilterFunctionNArguments* args, unsigned i, const RayQuery& query,
                   unsigned lane) {
  const unsigned N = args->N;
  RTCRayN* ray = args->ray;
  const auto* mesh = static_cast<const TriangleMesh*>(args->geometryUserPtr);
  // Instanced rays arrive in object space: the city instance's transform is the identity.
  const Eigen::Vector3f org(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i),
                            RTCRayN_org_z(ray, N, i));
  const Eigen::Vector3f dir(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i),
                            RTCRayN_dir_z(ray, N, i));
  TriangleHit h = intersect_triangle(*mesh, RTCHitN_primID(args->hit, N, i), org, dir);
  if (h.hit && !(h.t > query.tnear[lane] && h.t < query.tfar[lane])) h.hit = false;
  return h;
}

RayQuery& query_of(const RTCFilterFunctionNArguments* args) {
  return *reinterpret_cast<RayQuery*>(const_cast<RTCIntersectContext*>(args->context));
}

// Makes candidate i the lane's nearest hit if it is nearer (ties: lower instance,
// geometry, primitive). Returns whether it did.
bool offer(const RTCFilterFunctionNArguments* args, unsigned i, RayQuery& query) {
  const unsigned inst = RTCHitN_instID(args->hit, args->N, i, 0);
  const unsigned geom = RTCHitN_geomID(args->hit, args->N, i);
  const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
  const unsigned lane = lane_of(args, i);
  ExactHit& best = query.best[lane];
  if (best.hit && best.inst == inst && best.geom == geom && best.prim == prim) return false;
  const TriangleHit h = decide(args, i, query, lane);
  if (!h.hit) return false;
  if (best.hit &&
      !(h.t < best.t ||
        (h.t == best.t && std::tie(inst, geom, prim) < std::tie(best.inst, best.geom, best.prim))))
    return false;
  best.hit = true;
  best.t = h.t;
  best.inst = inst;
  best.geom = geom;
  best.prim = prim;
  best.u = h.u;
  best.v = h.v;
  best.geometric_normal = h.geometric_normal;
  return true;
}

void intersect_filter(const RTCFilterFunctionNArguments* args) {
  RayQuery& query = query_of(args);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    // Collecting, no candidate is accepted: Embree keeps offering every one in the window.
    if (!offer(args, i, query) || query.collect) args->valid[i] = 0;
  }
}

void occluded_filter(const RTCFilterFunctionNArguments* args) {
  const RayQuery& query = query_of(args);
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] == -1 && !decide(args, i, query, lane_of(args, i)).hit) args->valid[i] = 0;
}

// Half-width of the window around a nearest hit: far above the error of a float t even
// for grazing rays (~1e-7 / cos of the incidence angle), in t units.
double tie_window(double t) { return 1e-3 * t + 1e-4; }

}  // namespace

void set_packet_ray(RTCRay16& ray, int lane, const Eigen::Vector3f& origin,
                    const Eigen::Vector3f& direction, unsigned mask) {
  ray.org_x[lane] = origin.x();
  ray.org_y[lane] = origin.y();
  ray.org_z[lane] = origin.z();
  ray.dir_x[lane] = direction.x();
  ray.dir_y[lane] = direction.y();
  ray.dir_z[lane] = direction.z();
  ray.time[lane] = 0.0f;
  ray.mask[lane] = mask;
  ray.id[lane] = static_cast<unsigned>(lane);
  ray.flags[lane] = 0;
}

void FrameScene::intersect16(const int* valid, RTCRayHit16& rh, RayQuery& query) const {
  rtcIntersect16(valid, scene_, &query.context, &rh);
  RTCRayHit16 hits;
  RTCRay16& window = hits.ray;
  alignas(64) int window_valid[16];
  bool any = false;
  for (int i = 0; i < 16; ++i) {
    const ExactHit& best = query.best[i];
    window_valid[i] = valid[i] == -1 && best.hit ? -1 : 0;
    any |= window_valid[i] != 0;
    set_packet_ray(window, i, Eigen::Vector3f(rh.ray.org_x[i], rh.ray.org_y[i], rh.ray.org_z[i]),
                   Eigen::Vector3f(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]),
                   rh.ray.mask[i]);
    hits.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    hits.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    const double w = window_valid[i] ? tie_window(best.t) : 0.0;
    const float lo = std::max(query.tnear[i], static_cast<float>(best.t - w));
    const float hi = static_cast<float>(best.t + w);
    const ExactHit keep = best;
    query.set_range(i, lo, hi, &window.tnear[i], &window.tfar[i]);
    query.best[i] = keep;
  }
  if (!any) return;
  query.collect = true;
  rtcIntersect16(window_valid, scene_, &query.context, &hits);
  query.collect = false;
}

void FrameScene::occluded16(const int* valid, RTCRay16& ray, RayQuery& query) const {
  // rtcOccluded16 with the COHERENT flag through the city instance never returns
  // (Embree 3.13.5); occlusion queries are incoherent whatever the caller asked.
  query.context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcOccluded16(valid, scene_, &query.context, &ray);
}

namespace {

// The single-ray query, with the same window pass as intersect16.
void intersect_exact1(RTCScene scene, RTCRayHit& rh, RayQuery& query) {
  rtcIntersect1(scene, &query.context, &rh);
  const ExactHit keep = query.best[0];
  if (!keep.hit) return;
  RTCRayHit window = rh;
  window.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  window.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  const double w = tie_window(keep.t);
  query.set_range(0, std::max(query.tnear[0], static_cast<float>(keep.t - w)),
                  static_cast<float>(keep.t + w), &window.ray.tnear, &window.ray.tfar);
  query.best[0] = keep;
  query.collect = true;
  rtcIntersect1(scene, &query.context, &window);
  query.collect = false;
}

}  // namespace

void attach_triangle_mesh(RTCScene scene, const TriangleMesh& mesh, unsigned geom_id,
                          unsigned mask) {
  CSRD_CHECK(mesh.indices.size() % 3 == 0, "index count not a multiple of 3");
  RTCGeometry geom = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  // Every triangle gets its own three grown vertices. Embree-owned buffers carry the
  // padding its SIMD loads need.
  const size_t n = mesh.num_triangles();
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
  for (size_t t = 0; t < n; ++t) {
    grown_triangle(mesh, static_cast<unsigned>(t), kCandidateMarginM, vertices + 9 * t);
    for (unsigned k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(3 * t + k);
  }
  rtcSetGeometryUserData(geom, const_cast<TriangleMesh*>(&mesh));
  rtcSetGeometryIntersectFilterFunction(geom, intersect_filter);
  rtcSetGeometryOccludedFilterFunction(geom, occluded_filter);
  rtcSetGeometryMask(geom, mask);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, geom_id);
  rtcReleaseGeometry(geom);
  check_embree("attaching a triangle mesh");
}

StaticScene::StaticScene(std::vector<TriangleMesh> meshes) : meshes_(std::move(meshes)) {
  scene_ = rtcNewScene(embree_device());
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);  // conservative traversal: no lost candidates
  for (size_t i = 0; i < meshes_.size(); ++i)
    attach_triangle_mesh(scene_, meshes_[i], static_cast<unsigned>(i), 0xFFFFFFFFu);
  rtcCommitScene(scene_);
  check_embree("committing the static city scene");
}

StaticScene::~StaticScene() {
  if (scene_) rtcReleaseScene(scene_);
}

FrameScene::FrameScene(std::shared_ptr<const StaticScene> city, std::vector<PersonGeometry> people)
    : city_(std::move(city)), people_(std::move(people)) {
  scene_ = rtcNewScene(embree_device());
  // Rebuilt every frame; measured: LOW builds no faster here than MEDIUM, which traces faster.
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry instance = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(instance, city_->handle());
  const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
  rtcSetGeometryMask(instance, kCityMask);
  rtcCommitGeometry(instance);
  rtcAttachGeometryByID(scene_, instance, 0);
  rtcReleaseGeometry(instance);
  for (size_t k = 0; k < people_.size(); ++k)
    attach_triangle_mesh(scene_, people_[k].mesh, static_cast<unsigned>(k + 1), person_mask(k));
  rtcCommitScene(scene_);
  check_embree("committing a frame scene");
}

FrameScene::~FrameScene() {
  if (scene_) rtcReleaseScene(scene_);
}

const TriangleMesh& FrameScene::mesh_of(unsigned inst_id, unsigned geom_id) const {
  if (inst_id != RTC_INVALID_GEOMETRY_ID) return city_->meshes().at(geom_id);
  return people_.at(geom_id - 1).mesh;
}

int FrameScene::subject_of(unsigned inst_id, unsigned geom_id) const {
  if (inst_id != RTC_INVALID_GEOMETRY_ID) return 0;
  return people_.at(geom_id - 1).subject_id;
}

SceneHit FrameScene::intersect(const Vec3& o, const Vec3& d, double t_near, double t_far,
                               unsigned mask) const {
  RayQuery query(false);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(o.x());
  rh.ray.org_y = static_cast<float>(o.y());
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  query.set_range(0, static_cast<float>(t_near), static_cast<float>(t_far), &rh.ray.tnear,
                  &rh.ray.tfar);
  rh.ray.time = 0.0f;
  rh.ray.mask = mask;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  intersect_exact1(scene_, rh, query);
  const ExactHit& best = query.best[0];
  SceneHit hit;
  if (!best.hit) return hit;
  hit.hit = true;
  hit.t = static_cast<float>(best.t);
  hit.subject_id = subject_of(best.inst, best.geom);
  hit.mesh = &mesh_of(best.inst, best.geom);
  hit.prim_id = best.prim;
  hit.u = best.u;
  hit.v = best.v;
  hit.geometric_normal = best.geometric_normal;
  return hit;
}

bool FrameScene::occluded(const Vec3& o, const Vec3& d, double t_near, double t_far,
                          unsigned mask) const {
  if (t_far <= t_near) return false;
  RayQuery query(false);
  RTCRay ray;
  ray.org_x = static_cast<float>(o.x());
  ray.org_y = static_cast<float>(o.y());
  ray.org_z = static_cast<float>(o.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  query.set_range(0, static_cast<float>(t_near), static_cast<float>(t_far), &ray.tnear, &ray.tfar);
  ray.time = 0.0f;
  ray.mask = mask;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(scene_, &query.context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

}  // namespace csrd
