// Embree scenes: one device per process; a city layout committed once as a static
// scene and instanced into each frame's top-level scene, where the posed people are
// plain triangle geometries re-built every frame.
#pragma once

#include <embree3/rtcore.h>

#include <limits>
#include <memory>
#include <vector>

#include "core/geometry.h"
#include "core/triangle_mesh.h"

namespace csrd {

// The process-wide Embree device. Embree reports errors through a callback that must
// not throw; they are recorded and turned into exceptions by check_embree().
RTCDevice embree_device();
void check_embree(const char* what);

class StaticScene {
 public:
  explicit StaticScene(std::vector<TriangleMesh> meshes);
  ~StaticScene();
  StaticScene(const StaticScene&) = delete;
  StaticScene& operator=(const StaticScene&) = delete;

  RTCScene handle() const { return scene_; }
  const std::vector<TriangleMesh>& meshes() const { return meshes_; }

 private:
  std::vector<TriangleMesh> meshes_;  // geometry id = index
  RTCScene scene_ = nullptr;
};

struct PersonGeometry {
  int subject_id = 0;
  TriangleMesh mesh;  // world frame
};

// A hit as csrd decided it (triangle_hit.h).
struct ExactHit {
  bool hit = false;
  double t = 0.0;
  unsigned inst = RTC_INVALID_GEOMETRY_ID, geom = RTC_INVALID_GEOMETRY_ID, prim = 0;
  float u = 0.0f, v = 0.0f;
  Eigen::Vector3f geometric_normal = Eigen::Vector3f::UnitZ();  // unnormalised, world
};

// One Embree query of up to 16 rays (ray id = lane). Embree only proposes candidate
// triangles: the geometries carry grown triangles and csrd's filter functions accept a
// candidate only where intersect_triangle() hits within the lane's true [tnear, tfar],
// keeping the nearest (ties broken by instance, geometry, primitive). Embree traces a
// slightly wider range so that no candidate at either end is lost to its rounding.
struct RayQuery {
  RTCIntersectContext context;  // first member: the filters cast Embree's pointer back
  float tnear[16], tfar[16];
  ExactHit best[16];
  bool collect = false;  // intersection filter: record the nearest hit, accept none
  explicit RayQuery(bool coherent);
  // Records lane i's range; returns the range to give Embree in *embree_tnear/tfar.
  void set_range(int lane, float t_near, float t_far, float* embree_tnear, float* embree_tfar);
};

// Lane `lane` of a ray packet: origin, direction, mask, ray id = lane. The one place
// packets are filled; ranges go through RayQuery::set_range.
void set_packet_ray(RTCRay16& ray, int lane, const Eigen::Vector3f& origin,
                    const Eigen::Vector3f& direction, unsigned mask);

struct SceneHit {
  bool hit = false;
  float t = 0.0f;
  int subject_id = 0;  // 0 = not a person
  const TriangleMesh* mesh = nullptr;
  unsigned prim_id = 0;
  float u = 0.0f, v = 0.0f;                                     // barycentrics of the hit triangle
  Eigen::Vector3f geometric_normal = Eigen::Vector3f::UnitZ();  // unnormalised, world
};

class FrameScene {
 public:
  // Mask bit of the static city; person k gets bit (k % 31).
  static constexpr unsigned kCityMask = 0x80000000u;

  FrameScene(std::shared_ptr<const StaticScene> city, std::vector<PersonGeometry> people);
  ~FrameScene();
  FrameScene(const FrameScene&) = delete;
  FrameScene& operator=(const FrameScene&) = delete;

  RTCScene handle() const { return scene_; }
  const std::vector<PersonGeometry>& people() const { return people_; }
  const StaticScene& city() const { return *city_; }
  static unsigned person_mask(size_t person_index) { return 1u << (person_index % 31); }

  // Nearest hits (query.best) of the valid lanes of `rh`, whose ranges were set through
  // query.set_range. Embree stops offering candidates beyond its own t of the nearest
  // one, so surfaces within its rounding of each other (creases, parts that
  // interpenetrate) would be ordered by the kernel; a second pass offers every candidate
  // in a narrow window around each nearest hit, and csrd's t orders them.
  void intersect16(const int* valid, RTCRayHit16& rh, RayQuery& query) const;
  // Occlusion of the valid lanes of `ray` (ranges set through query.set_range): lane i is
  // blocked when ray.tfar[i] < 0 afterwards.
  void occluded16(const int* valid, RTCRay16& ray, RayQuery& query) const;

  SceneHit intersect(const Vec3& origin, const Vec3& direction, double t_near, double t_far,
                     unsigned mask = 0xFFFFFFFFu) const;
  bool occluded(const Vec3& origin, const Vec3& direction, double t_near, double t_far,
                unsigned mask = 0xFFFFFFFFu) const;

  // Resolves the ids Embree reports for a hit (instance id, geometry id).
  const TriangleMesh& mesh_of(unsigned inst_id, unsigned geom_id) const;
  int subject_of(unsigned inst_id, unsigned geom_id) const;

 private:
  std::shared_ptr<const StaticScene> city_;
  std::vector<PersonGeometry> people_;  // geometry id = 1 + index (0 is the city instance)
  RTCScene scene_ = nullptr;
};

// Commits a triangle mesh as a new geometry of `scene` under `geom_id`. The mesh must
// outlive the scene: the filter functions read its triangles.
void attach_triangle_mesh(RTCScene scene, const TriangleMesh& mesh, unsigned geom_id,
                          unsigned mask);

}  // namespace csrd
