#include "generator/embree_scene.h"

#include <cstring>
#include <mutex>
#include <string>

#include "core/error.h"

namespace csrd {

namespace {
thread_local std::string embree_error_message;

void on_embree_error(void*, RTCError code, const char* message) {
  embree_error_message =
      "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
}
}  // namespace

RTCDevice embree_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) throw std::runtime_error("cannot create the Embree device");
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

void attach_triangle_mesh(RTCScene scene, const TriangleMesh& mesh, unsigned geom_id,
                          unsigned mask) {
  CSRD_CHECK(mesh.indices.size() % 3 == 0, "index count not a multiple of 3");
  RTCGeometry geom = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree-owned buffers carry the padding its SIMD loads need.
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               mesh.positions.size()));
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    std::memcpy(vertices + 3 * i, mesh.positions[i].data(), 3 * sizeof(float));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.num_triangles()));
  std::memcpy(indices, mesh.indices.data(), mesh.indices.size() * sizeof(unsigned));
  rtcSetGeometryMask(geom, mask);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, geom_id);
  rtcReleaseGeometry(geom);
  check_embree("attaching a triangle mesh");
}

StaticScene::StaticScene(std::vector<TriangleMesh> meshes) : meshes_(std::move(meshes)) {
  scene_ = rtcNewScene(embree_device());
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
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
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(o.x());
  rh.ray.org_y = static_cast<float>(o.y());
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(t_near);
  rh.ray.tfar = static_cast<float>(t_far);
  rh.ray.time = 0.0f;
  rh.ray.mask = mask;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rh);
  SceneHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.t = rh.ray.tfar;
  hit.subject_id = subject_of(rh.hit.instID[0], rh.hit.geomID);
  hit.mesh = &mesh_of(rh.hit.instID[0], rh.hit.geomID);
  hit.prim_id = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  hit.geometric_normal = Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  return hit;
}

bool FrameScene::occluded(const Vec3& o, const Vec3& d, double t_near, double t_far,
                          unsigned mask) const {
  if (t_far <= t_near) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = static_cast<float>(o.x());
  ray.org_y = static_cast<float>(o.y());
  ray.org_z = static_cast<float>(o.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = static_cast<float>(t_near);
  ray.tfar = static_cast<float>(t_far);
  ray.time = 0.0f;
  ray.mask = mask;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(scene_, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

}  // namespace csrd
