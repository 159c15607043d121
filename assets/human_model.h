// A rigged humanoid loaded from glTF (.gltf or .glb) and converted to the csrd body
// frame: origin on the ground between the feet, +x forward (where the face looks),
// +y the person's left, +z up, meters. The mesh is the rest (bind) pose; posing is
// linear-blend skinning (posed_human.h).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "assets/body_part.h"
#include "assets/coco_joint_map.h"
#include "assets/mixamo_skeleton.h"
#include "core/geometry.h"
#include "core/material.h"

namespace csrd {

struct HumanJoint {
  std::string name;                   // without the "mixamorig:" prefix
  int parent = -1;                    // index into HumanModel::joints(), -1 for the root
  Vec3 rest_position = Vec3::Zero();  // body frame
};

// One glTF primitive: which body part it is and the colour it brings along.
struct HumanSurface {
  std::string name;  // material name (or mesh name when the material has none)
  BodyPart part = BodyPart::kOther;
  Material own_material;  // from baseColorFactor; used for BodyPart::kOther
};

class HumanModel {
 public:
  // Throws InputError(path, field, message) for a missing or invalid file, missing
  // buffers, no skin, missing Mixamo joints, non-triangle primitives, more than four
  // influences per vertex. Missing normals are computed.
  static HumanModel load_gltf(const std::filesystem::path& path);
  // The same from the bytes of a .gltf (JSON) or .glb file (told apart by the GLB magic);
  // `source_name` names it in errors and external buffers resolve against `base_dir`.
  static HumanModel load_gltf_bytes(const std::string& bytes, const std::string& source_name,
                                    const std::filesystem::path& base_dir);

  const std::string& name() const { return name_; }  // file stem
  const std::vector<HumanJoint>& joints() const { return joints_; }
  // Index into joints() of a required joint (always present after loading).
  int joint_index(MixamoJoint joint) const { return mixamo_index_[joint]; }
  Vec3 rest_joint(MixamoJoint joint) const { return joints_[joint_index(joint)].rest_position; }

  // Rest mesh in the body frame, one entry per vertex.
  const std::vector<Eigen::Vector3f>& positions() const { return positions_; }
  const std::vector<Eigen::Vector3f>& normals() const { return normals_; }
  const std::vector<Eigen::Vector2f>& uvs() const { return uvs_; }  // meters where authored so
  const std::vector<std::array<uint16_t, 4>>& skin_joints() const { return skin_joints_; }
  const std::vector<std::array<float, 4>>& skin_weights() const { return skin_weights_; }
  const std::vector<uint32_t>& indices() const { return indices_; }
  const std::vector<uint16_t>& triangle_surface() const { return triangle_surface_; }
  // The joint that moves each triangle most (largest skin weight summed over its three
  // vertices): which part of the body a surface point belongs to.
  const std::vector<uint16_t>& triangle_joint() const { return triangle_joint_; }
  const std::vector<HumanSurface>& surfaces() const { return surfaces_; }
  size_t num_vertices() const { return positions_.size(); }
  size_t num_triangles() const { return indices_.size() / 3; }

  // Top of the head (hair included, hat excluded) above the soles at rest.
  double rest_height_m() const { return rest_height_m_; }
  // Where the COCO-17 joints sit on this skeleton (coco_joint_map.h).
  const CocoJointAnchors& coco_anchors() const { return coco_anchors_; }

 private:
  friend class HumanModelLoader;
  std::string name_;
  std::vector<HumanJoint> joints_;
  std::array<int, kNumMixamoJoints> mixamo_index_{};
  std::vector<Eigen::Vector3f> positions_, normals_;
  std::vector<Eigen::Vector2f> uvs_;
  std::vector<std::array<uint16_t, 4>> skin_joints_;
  std::vector<std::array<float, 4>> skin_weights_;
  std::vector<uint32_t> indices_;
  std::vector<uint16_t> triangle_surface_;
  std::vector<uint16_t> triangle_joint_;
  std::vector<HumanSurface> surfaces_;
  double rest_height_m_ = 0.0;
  CocoJointAnchors coco_anchors_{};
};

// The base humanoids shipped in <data_dir>/assets/humans/, in Appearance::base_model
// order; data_dir defaults to the build's CSRD_DEFAULT_DATA_DIR.
const std::vector<std::string>& shipped_human_files();
std::filesystem::path shipped_humans_dir(const std::filesystem::path& data_dir = {});
std::vector<HumanModel> load_shipped_humans(const std::filesystem::path& data_dir = {});

}  // namespace csrd
