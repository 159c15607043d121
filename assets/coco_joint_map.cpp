#include "assets/coco_joint_map.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "assets/human_model.h"

namespace csrd {

namespace {

// Face points relative to the Head joint, in units of the head length L (Head to
// HeadTop_End): height along the head axis and the direction of the ray that finds the
// surface, plus a fallback distance when the ray misses (an unusual mesh).
struct FacePoint {
  double height_l;
  double azimuth_deg;  // 0 = forward, +90 = the person's left
  double fallback_l;
};
FacePoint face_point(CocoJoint j) {
  switch (j) {
    case kNose:
      return {0.10, 0.0, 0.75};
    case kLeftEye:
      return {0.32, 20.0, 0.62};
    case kRightEye:
      return {0.32, -20.0, 0.62};
    case kLeftEar:
      return {0.19, 95.0, 0.52};
    case kRightEar:
      return {0.19, -95.0, 0.52};
    default:
      return {0, 0, 0};
  }
}

// Face points sit on the skin: seen when the first surface is within this of them.
constexpr double kFacePointRadiusM = 0.03;
// The body's radius around a joint: its thickness in front of and behind the joint at
// rest (searched up to kRadiusSearchM), times a factor for the pose (an arm swung in
// front of the shoulder, a bent torso), plus a margin. Chosen on csrd2 frames 1000-1039:
// unoccluded front- and back-facing people at 5-15 m show shoulders and hips, people seen
// from the side hide the far ones.
constexpr double kRadiusSearchM = 0.35;
constexpr double kRadiusPoseFactor = 2.6;
constexpr double kRadiusMarginM = 0.02;

// Möller-Trumbore; distance along the ray or nothing.
std::optional<double> ray_triangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b,
                                   const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return std::nullopt;
  const Vec3 s = o - a;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return std::nullopt;
  const Vec3 q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return std::nullopt;
  const double t = e2.dot(q) / det;
  if (t <= 0) return std::nullopt;
  return t;
}

// Closest point on triangle (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

MixamoJoint coco_source_joint(CocoJoint joint) {
  switch (joint) {
    case kLeftShoulder:
      return kMxLeftArm;
    case kRightShoulder:
      return kMxRightArm;
    case kLeftElbow:
      return kMxLeftForeArm;
    case kRightElbow:
      return kMxRightForeArm;
    case kLeftWrist:
      return kMxLeftHand;
    case kRightWrist:
      return kMxRightHand;
    case kLeftHip:
      return kMxLeftUpLeg;
    case kRightHip:
      return kMxRightUpLeg;
    case kLeftKnee:
      return kMxLeftLeg;
    case kRightKnee:
      return kMxRightLeg;
    case kLeftAnkle:
      return kMxLeftFoot;
    case kRightAnkle:
      return kMxRightFoot;
    default:
      return kMxHead;
  }
}

bool coco_is_face_point(CocoJoint joint) { return joint <= kRightEar; }

CocoJointAnchors compute_coco_anchors(const HumanModel& model) {
  const auto& pos = model.positions();
  const auto& idx = model.indices();
  auto vertex = [&](uint32_t i) { return Vec3(pos[i].cast<double>()); };
  // Face points land on skin/eyes (not hair that may cover an ear, not a hat).
  auto is_face_surface = [&](size_t t) {
    const BodyPart p = model.surfaces()[model.triangle_surface()[t]].part;
    return p == BodyPart::kSkin || p == BodyPart::kEyes || p == BodyPart::kOther;
  };
  const Vec3 head = model.rest_joint(kMxHead);
  const Vec3 top = model.rest_joint(kMxHeadTopEnd);
  const double head_l = (top - head).norm();
  const Vec3 axis = (top - head) / head_l;

  CocoJointAnchors anchors;
  for (int c = 0; c < kNumCocoJoints; ++c) {
    const CocoJoint cj = static_cast<CocoJoint>(c);
    CocoJointAnchor& a = anchors[c];
    a.joint = model.joint_index(coco_source_joint(cj));
    if (!coco_is_face_point(cj)) {
      a.rest_position = model.joints()[a.joint].rest_position;
    } else {
      const FacePoint f = face_point(cj);
      const Vec3 origin = head + axis * (f.height_l * head_l);
      const double az = deg_to_rad(f.azimuth_deg);
      Vec3 dir = Vec3(std::cos(az), std::sin(az), 0.0);
      dir = (dir - dir.dot(axis) * axis).normalized();
      double best = -1.0;  // farthest hit: the outer surface
      for (size_t t = 0; t < model.num_triangles(); ++t) {
        if (!is_face_surface(t)) continue;
        const auto hit = ray_triangle(origin, dir, vertex(idx[3 * t]), vertex(idx[3 * t + 1]),
                                      vertex(idx[3 * t + 2]));
        if (hit && *hit < 1.5 * head_l) best = std::max(best, *hit);
      }
      a.rest_position = origin + dir * (best > 0 ? best : f.fallback_l * head_l);
    }
    double d2 = 1e300;
    for (size_t t = 0; t < model.num_triangles(); ++t) {
      if (is_accessory(model.surfaces()[model.triangle_surface()[t]].part)) continue;
      const Vec3 q = closest_on_triangle(a.rest_position, vertex(idx[3 * t]),
                                         vertex(idx[3 * t + 1]), vertex(idx[3 * t + 2]));
      d2 = std::min(d2, (q - a.rest_position).squaredNorm());
    }
    a.surface_depth_m = std::sqrt(d2);

    // The keypoint's body part: its joint, parent, grandparent and children.
    const auto& joints = model.joints();
    std::vector<int> cover = {a.joint};
    const int parent = joints[a.joint].parent;
    if (parent >= 0) {
      cover.push_back(parent);
      if (joints[parent].parent >= 0) cover.push_back(joints[parent].parent);
    }
    for (size_t k = 0; k < joints.size(); ++k)
      if (joints[k].parent == a.joint) cover.push_back(static_cast<int>(k));
    std::sort(cover.begin(), cover.end());
    cover.erase(std::unique(cover.begin(), cover.end()), cover.end());
    a.covering_joints = cover;

    if (coco_is_face_point(cj)) {
      a.local_radius_m = kFacePointRadiusM;
      continue;
    }
    // The body's thickness in front of and behind the joint: people are seen along
    // nearly horizontal rays, mostly from the front or the back. Seen from the side a joint
    // lies behind the body's width, which is exactly what must count as occluded.
    std::vector<size_t> near;
    for (size_t t = 0; t < model.num_triangles(); ++t) {
      if (is_accessory(model.surfaces()[model.triangle_surface()[t]].part)) continue;
      for (int k = 0; k < 3; ++k)
        if ((vertex(idx[3 * t + k]) - a.rest_position).norm() < kRadiusSearchM) {
          near.push_back(t);
          break;
        }
    }
    double thickness = 0.0;
    for (const double azimuth_deg : {-15.0, 0.0, 15.0, 165.0, 180.0, 195.0}) {
      const double phi = deg_to_rad(azimuth_deg);
      const Vec3 dir(std::cos(phi), std::sin(phi), 0.0);
      double first = kRadiusSearchM;
      for (size_t t : near) {
        const auto hit = ray_triangle(a.rest_position, dir, vertex(idx[3 * t]),
                                      vertex(idx[3 * t + 1]), vertex(idx[3 * t + 2]));
        if (hit && *hit > 0.0) first = std::min(first, *hit);
      }
      thickness = std::max(thickness, first);
    }
    a.local_radius_m = kRadiusPoseFactor * thickness + kRadiusMarginM;
  }
  return anchors;
}

}  // namespace csrd
