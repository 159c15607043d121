#include "generator/frame_builder.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "generator/annotate.h"
#include "generator/city_meshes.h"

namespace csrd {

namespace {

AppearanceConfig appearance_config(const SceneConfig& c) {
  AppearanceConfig a;
  a.num_identities = c.identities;
  a.lookalike_share = c.lookalike_share;
  a.train_identities = c.train_identities();
  a.seed = c.seed;
  a.num_base_models = static_cast<int>(c.humans.size());
  return a;
}

TriangleMesh to_world(const TriangleMesh& body, const Rigid3& world_from_body) {
  TriangleMesh out = body;
  const Eigen::Matrix3f r = world_from_body.linear().cast<float>();
  const Eigen::Vector3f t = world_from_body.translation().cast<float>();
  for (auto& p : out.positions) p = r * p + t;
  for (auto& n : out.normals) n = r * n;
  return out;
}

// Exit distance of a ray from `from` (inside the box) along `dir` out of |x|<hx, |y|<hy.
double exit_distance(const Vec2& from, const Vec2& dir, const Vec2& half) {
  double t = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 2; ++a) {
    if (std::abs(dir[a]) < 1e-12) continue;
    const double bound = dir[a] > 0 ? half[a] : -half[a];
    t = std::min(t, (bound - from[a]) / dir[a]);
  }
  return std::max(t, 0.0);
}

}  // namespace

PinholeCamera top_view_camera(const SceneConfig& c) {
  PinholeCamera cam;
  cam.width = c.width;
  cam.height = c.height;
  cam.K =
      intrinsics_from_sensor(c.width, c.height, c.focal_mm, c.sensor_width_mm, c.sensor_height_mm);
  const double hx = c.area_x_m / 2 + c.top_margin_m, hy = c.area_y_m / 2 + c.top_margin_m;
  const double height =
      std::max(hx * cam.K(0, 0) / (c.width / 2.0), hy * cam.K(1, 1) / (c.height / 2.0));
  Rigid3 world_from_cam = Rigid3::Identity();
  world_from_cam.linear() << 1, 0, 0,  //
      0, -1, 0,                        //
      0, 0, -1;
  world_from_cam.translation() = Vec3(0, 0, height);
  cam.cam_from_world = world_from_cam.inverse();
  return cam;
}

FrameBuilder::FrameBuilder(SceneConfig config)
    : config_(std::move(config)), appearance_(appearance_config(config_)) {
  for (const auto& name : config_.humans)
    humans_.push_back(HumanModel::load_gltf(resolve_data_path(name)));
}

std::shared_ptr<const CityEntry> FrameBuilder::city(int layout_index) const {
  std::lock_guard<std::mutex> lock(city_mutex_);
  auto it = cities_.find(layout_index);
  if (it != cities_.end()) return it->second;
  auto entry = std::make_shared<CityEntry>();
  entry->layout = sample_city_layout(config_, layout_index);
  CityMeshes meshes = build_city_meshes(entry->layout);
  std::vector<TriangleMesh> list;
  list.push_back(std::move(meshes.ground));
  list.push_back(std::move(meshes.buildings));
  list.push_back(std::move(meshes.props));
  entry->scene = std::make_shared<StaticScene>(std::move(list));
  cities_[layout_index] = entry;
  return entry;
}

std::vector<PlacedPerson> FrameBuilder::place_people(int frame, Rng& rng, const CityLayout& layout,
                                                     Rng* rig) const {
  const SceneConfig& c = config_;
  const int walkers = rng.uniform_int(c.walkers_min, c.walkers_max);
  const int total = walkers + c.camera_wearers;
  const Vec2 half(c.area_x_m / 2, c.area_y_m / 2);
  // The rendered cameras' draws: the frame's stream, or the rig's for static cameras.
  Rng& cams = rig ? *rig : rng;
  const Vec2 focus(cams.uniform(-0.15, 0.15) * c.area_x_m, cams.uniform(-0.15, 0.15) * c.area_y_m);
  const double arc_start = cams.uniform(-180.0, 180.0);

  // Distinct identities (one person is not in two places) from the split's pool: a partial
  // Fisher-Yates shuffle of the pool.
  const IdentityPool pool = appearance_.pool(c.split_of(frame) == "test");
  CSRD_CHECK(pool.size() >= total, "identity pool smaller than a frame's people");
  std::vector<int> identities(pool.size());
  for (int k = 0; k < pool.size(); ++k) identities[k] = pool.begin + k;
  for (int k = 0; k < total; ++k) {
    Rng& r = k < c.views ? cams : rng;  // a static camera's wearer is the same person
    std::swap(identities[k], identities[r.uniform_int(k, pool.size() - 1)]);
  }

  std::vector<PlacedPerson> people;
  people.reserve(total);
  for (int i = 0; i < total; ++i) {
    PlacedPerson p;
    p.id = i + 1;
    p.is_camera_wearer = i < c.camera_wearers;
    p.view = i < c.views ? i + 1 : 0;
    p.identity = identities[i];
    Appearance look = appearance_.appearance(p.identity);
    // A head camera's strap replaces a cap, whose peak would sit in the camera's view.
    if (p.is_camera_wearer) look.has_hat = false;
    // The identity fixes the body; the config's height range rescales it.
    const double t = std::clamp((look.height_m - 1.50) / 0.45, 0.0, 1.0);
    p.shape.height_m = c.height_min_m + t * (c.height_max_m - c.height_min_m);
    p.shape.build = look.build;
    Rng& r = p.view ? cams : rng;
    p.gait.walking = r.bernoulli(c.walking_share);
    if (p.view && rig) p.gait.walking = false;  // a static camera's wearer stands still
    p.gait.phase = r.uniform();
    p.gait.stride_scale = r.uniform(0.8, 1.1);
    p.gait.arm_swing_scale = r.uniform(0.7, 1.2);
    double head_turn_deg = 0.0, pitch_deg = 0.0;
    if (p.view) {
      head_turn_deg = r.uniform(-c.head_turn_deg_max, c.head_turn_deg_max);
      pitch_deg = r.uniform(c.pitch_deg_min, c.pitch_deg_max);
    } else {
      head_turn_deg = rng.uniform(-20.0, 20.0);
    }
    p.gait.head_yaw_deg = head_turn_deg;
    p.gait.head_pitch_deg = p.view ? pitch_deg : rng.uniform(-8.0, 4.0);
    const HumanModel& model = humans_[look.base_model % humans_.size()];
    p.posed = pose_human(model, p.shape, p.gait, look);

    // Placement by rejection: rendered cameras stand around the focus point facing it,
    // everyone else anywhere in the area (or in the crowd disc around the focus) facing
    // anywhere.
    bool placed = false;
    for (int attempt = 0; attempt < 400 && !placed; ++attempt) {
      if (p.view) {
        const double a = deg_to_rad(arc_start + c.camera_arc_deg *
                                                    ((p.view - 1) + r.uniform(0.2, 0.8)) / c.views);
        const Vec2 dir(std::cos(a), std::sin(a));
        const double reach = exit_distance(focus, dir, half - Vec2(0.5, 0.5));
        p.position = focus + dir * reach * r.uniform(1.0 - c.camera_band, 0.97);
        const Vec2 to_focus = focus - p.position;
        p.yaw_deg = wrap_deg(rad_to_deg(std::atan2(to_focus.y(), to_focus.x())) +
                             r.uniform(-c.aim_spread_deg, c.aim_spread_deg));
      } else if (c.crowd_radius_m > 0) {
        const double radius = c.crowd_radius_m * std::sqrt(rng.uniform());
        const double a = rng.uniform(-kPi, kPi);
        p.position = focus + radius * Vec2(std::cos(a), std::sin(a));
        p.yaw_deg = rng.uniform(-180.0, 180.0);
        if (std::abs(p.position.x()) > half.x() || std::abs(p.position.y()) > half.y()) continue;
      } else {
        p.position = Vec2(rng.uniform(-half.x(), half.x()), rng.uniform(-half.y(), half.y()));
        p.yaw_deg = rng.uniform(-180.0, 180.0);
      }
      const double r = p.posed.footprint_radius_m;
      if (layout.obstacle_gap(p.position, r) < c.prop_clearance_m) continue;
      bool clear = true;
      for (const auto& q : people) {
        const double need = std::max(c.min_distance_m, r + q.posed.footprint_radius_m + 0.05);
        if ((q.position - p.position).norm() < need) {
          clear = false;
          break;
        }
      }
      placed = clear;
    }
    if (!placed)
      throw InputError("config", "/people/walkers_max",
                       "frame " + std::to_string(frame) + ": could not place person " +
                           std::to_string(p.id) + " of " + std::to_string(total) +
                           " without overlapping others or props; lower the people counts, "
                           "min_distance_m or the number of props, or enlarge the area" +
                           (c.crowd_radius_m > 0 ? " or people.crowd_radius_m" : ""));
    const Eigen::AngleAxisd yaw(deg_to_rad(p.yaw_deg), Vec3::UnitZ());
    p.world_from_body = Rigid3::Identity();
    p.world_from_body.linear() = yaw.toRotationMatrix();
    const Vec3 ground_offset =
        p.world_from_body.linear() * Vec3(p.posed.ground_point.x(), p.posed.ground_point.y(), 0.0);
    p.world_from_body.translation() = Vec3(p.position.x(), p.position.y(), 0.0) - ground_offset;
    people.push_back(std::move(p));
  }
  return people;
}

BuiltFrame FrameBuilder::build(int frame, ListingRule rule) const {
  const SceneConfig& c = config_;
  Rng rng = Rng::stream({c.seed, kFrameStream, static_cast<uint64_t>(frame)});
  BuiltFrame out;
  FrameAnnotation& ann = out.annotation;
  ann.frame = frame;
  ann.split = c.split_of(frame);
  const int layout_index = rng.uniform_int(0, c.layouts - 1);
  out.city = city(layout_index);
  ann.environment.layout_index = layout_index;
  ann.environment.layout_seed = out.city->layout.seed;
  ann.environment.sun_azimuth_deg = rng.uniform(c.sun_azimuth_deg_min, c.sun_azimuth_deg_max);
  ann.environment.sun_elevation_deg = rng.uniform(c.sun_elevation_deg_min, c.sun_elevation_deg_max);

  // Static cameras: one rig per (layout, split), drawn from its own stream.
  Rng rig = Rng::stream({c.seed, kRigStream, static_cast<uint64_t>(layout_index),
                         static_cast<uint64_t>(ann.split == "test")});
  out.people = place_people(frame, rng, out.city->layout, c.static_cameras ? &rig : nullptr);

  std::vector<PersonGeometry> geometry;
  for (const auto& p : out.people) {
    geometry.push_back({p.id, to_world(p.posed.mesh, p.world_from_body)});
    SubjectAnnotation s;
    s.id = p.id;
    s.identity = p.identity;
    s.position = p.position;
    s.yaw_deg = p.yaw_deg;
    s.height_m = p.shape.height_m;
    s.is_camera_wearer = p.is_camera_wearer;
    s.walking = p.gait.walking;
    s.gait_phase = p.gait.walking ? p.gait.phase : 0.0;
    for (int k = 0; k < kNumCocoJoints; ++k)
      s.joints_world[k] = p.world_from_body * p.posed.coco_joints[k];
    ann.subjects.push_back(s);
  }
  out.scene = std::make_unique<FrameScene>(out.city->scene, std::move(geometry));

  const Mat3 K =
      intrinsics_from_sensor(c.width, c.height, c.focal_mm, c.sensor_width_mm, c.sensor_height_mm);
  for (const auto& p : out.people) {
    if (!p.view) continue;
    CameraAnnotation cam;
    cam.view = p.view;
    cam.wearer_id = p.id;
    cam.yaw_deg = wrap_deg(p.yaw_deg + p.gait.head_yaw_deg);
    cam.pitch_deg = p.gait.head_pitch_deg;
    cam.roll_deg = (c.static_cameras ? rig : rng).uniform(-c.roll_deg_max, c.roll_deg_max);
    cam.position = p.world_from_body * p.posed.eye_point;
    Rigid3 world_from_cam = Rigid3::Identity();
    world_from_cam.linear() = world_from_cam_rotation(cam.yaw_deg, cam.pitch_deg, cam.roll_deg);
    world_from_cam.translation() = cam.position;
    cam.camera.width = c.width;
    cam.camera.height = c.height;
    cam.camera.K = K;
    cam.camera.cam_from_world = world_from_cam.inverse();
    ann.cameras.push_back(cam);
  }
  std::sort(ann.cameras.begin(), ann.cameras.end(),
            [](const CameraAnnotation& a, const CameraAnnotation& b) { return a.view < b.view; });
  std::vector<PersonJoints> joints;
  for (size_t k = 0; k < out.people.size(); ++k) {
    const PosedHuman& posed = out.people[k].posed;
    joints.push_back({out.people[k].id, ann.subjects[k].joints_world, &posed.joint_covering_joints,
                      posed.joint_local_radius_m, &posed.triangle_joint});
  }
  for (const auto& cam : ann.cameras)
    ann.views.push_back(annotate_view(*out.scene, cam, joints, rule));
  ann.top = annotate_top_view(*out.scene, top_view_camera(c));
  return out;
}

}  // namespace csrd
