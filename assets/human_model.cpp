#include "assets/human_model.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>

#include "core/error.h"
#include "core/json_io.h"

namespace csrd {

namespace {

// Texture images are never needed (appearance colours the parts), so skip decoding;
// this also keeps files with unsupported image formats loadable.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

// External buffers are read through csrd's reader: regular files only and at most
// kMaxGltfBufferBytes, so a URI naming /dev/zero, a FIFO or a huge file is an error rather
// than a hang or exhausted memory. Paths are used as written (no shell-style expansion).
constexpr size_t kMaxGltfBufferBytes = size_t{512} << 20;

bool read_buffer_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                      void*) {
  try {
    const std::string bytes = read_file_bytes(path, kMaxGltfBufferBytes);
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const InputError& e) {
    if (err) *err += std::string("buffer file ") + e.what();
    return false;
  }
}
std::string path_as_written(const std::string& path, void*) { return path; }
bool file_exists(const std::string& path, void*) { return std::filesystem::exists(path); }

Mat4 node_local_matrix(const tinygltf::Node& n) {
  Mat4 m = Mat4::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = n.matrix[c * 4 + r];
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3)
    t.translate(Vec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) {
    t.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2])
                 .normalized());
  }
  if (n.scale.size() == 3) t.scale(Vec3(n.scale[0], n.scale[1], n.scale[2]));
  return t.matrix();
}

}  // namespace

// Reads a glTF file into a HumanModel; one instance per load so errors can name the file.
class HumanModelLoader {
 public:
  HumanModelLoader(std::string bytes, std::string source_name, std::filesystem::path base_dir)
      : bytes_(std::move(bytes)), file_(std::move(source_name)), base_dir_(std::move(base_dir)) {}

  HumanModel load();

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(file_, field, message);
  }
  // Reads an accessor as floats (integers converted, normalised types scaled to [0, 1]).
  std::vector<float> read_accessor(int index, int expected_components, const std::string& field,
                                   bool normalize_ints = true) const;
  void compute_globals();
  void add_primitive(const tinygltf::Primitive& prim, const std::vector<Mat4>& skin_mats,
                     const std::vector<int>& skin_to_joint, int rigid_joint,
                     const Mat4& rigid_world, const std::string& mesh_name,
                     const std::string& field);

  std::string bytes_;
  std::string file_;
  std::filesystem::path base_dir_;
  tinygltf::Model gltf_;
  std::vector<Mat4> global_;
  std::vector<int> node_parent_;
  std::map<int, int> node_to_joint_;
  HumanModel out_;
  std::vector<Vec3> world_pos_, world_nrm_;  // glTF world frame, before the body frame
};

std::vector<float> HumanModelLoader::read_accessor(int index, int expected_components,
                                                   const std::string& field,
                                                   bool normalize_ints) const {
  if (index < 0 || index >= static_cast<int>(gltf_.accessors.size())) {
    fail(field, "accessor index " + std::to_string(index) + " out of range");
  }
  const tinygltf::Accessor& a = gltf_.accessors[index];
  if (a.sparse.isSparse) fail(field, "sparse accessors are not supported");
  const int comps = tinygltf::GetNumComponentsInType(a.type);
  if (comps != expected_components) {
    fail(field, "expected " + std::to_string(expected_components) + " components, got " +
                    std::to_string(comps));
  }
  // A human has well under a million vertices; a larger count is a broken file, and is
  // refused before anything is allocated.
  constexpr size_t kMaxElements = size_t{1} << 26;
  if (a.count > kMaxElements)
    fail(field, "accessor count " + std::to_string(a.count) + " is implausibly large");
  if (a.bufferView < 0) return std::vector<float>(a.count * comps, 0.0f);  // zeros per spec
  if (a.bufferView >= static_cast<int>(gltf_.bufferViews.size())) {
    fail(field, "bufferView out of range");
  }
  const tinygltf::BufferView& v = gltf_.bufferViews[a.bufferView];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(gltf_.buffers.size())) {
    fail(field, "buffer out of range");
  }
  const std::vector<unsigned char>& data = gltf_.buffers[v.buffer].data;
  const int csize = tinygltf::GetComponentSizeInBytes(a.componentType);
  if (csize <= 0) fail(field, "unsupported component type");
  const size_t element = static_cast<size_t>(csize * comps);
  const size_t stride = v.byteStride ? v.byteStride : element;
  // Every quantity below is bounded (offsets by the buffer size, stride by 252 per the
  // spec, count by kMaxElements), so the sums cannot wrap.
  const size_t view_end = v.byteOffset + v.byteLength;
  if (v.byteOffset > data.size() || v.byteLength > data.size() || view_end > data.size() ||
      a.byteOffset > v.byteLength || stride > 4096) {
    fail(field, "bufferView lies outside its buffer (missing or truncated buffer?)");
  }
  const size_t base = v.byteOffset + a.byteOffset;
  if (a.count > 0 && base + stride * (a.count - 1) + element > view_end) {
    fail(field, "accessor reads past the end of its buffer (missing or truncated buffer?)");
  }
  std::vector<float> out(a.count * comps, 0.0f);
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = data.data() + base + stride * i;
    for (int c = 0; c < comps; ++c) {
      const unsigned char* q = p + c * csize;
      float value = 0.0f;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&value, q, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          value = *q / ((a.normalized && normalize_ints) ? 255.0f : 1.0f);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t s;
          std::memcpy(&s, q, 2);
          value = s / ((a.normalized && normalize_ints) ? 65535.0f : 1.0f);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          uint32_t s;
          std::memcpy(&s, q, 4);
          value = static_cast<float>(s);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
          int8_t s;
          std::memcpy(&s, q, 1);
          value = a.normalized ? std::max(s / 127.0f, -1.0f) : s;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          int16_t s;
          std::memcpy(&s, q, 2);
          value = a.normalized ? std::max(s / 32767.0f, -1.0f) : s;
          break;
        }
        default:
          fail(field, "unsupported component type");
      }
      out[i * comps + c] = value;
    }
  }
  return out;
}

void HumanModelLoader::compute_globals() {
  const size_t n = gltf_.nodes.size();
  node_parent_.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    for (int c : gltf_.nodes[i].children) {
      if (c < 0 || c >= static_cast<int>(n)) fail("nodes/" + std::to_string(i), "bad child index");
      if (node_parent_[c] >= 0 && node_parent_[c] != static_cast<int>(i))
        fail("nodes/" + std::to_string(c), "node has two parents (the nodes must form trees)");
      node_parent_[c] = static_cast<int>(i);
    }
  }
  // Iterative (an explicit chain, not recursion) so a long chain of nodes cannot
  // overflow the stack.
  global_.assign(n, Mat4::Identity());
  std::vector<int> state(n, 0);  // 0 todo, 1 on the current chain, 2 done
  std::vector<int> chain;
  for (size_t start = 0; start < n; ++start) {
    chain.clear();
    for (int i = static_cast<int>(start); i >= 0 && state[i] != 2; i = node_parent_[i]) {
      if (state[i] == 1) fail("nodes", "node hierarchy has a cycle");
      state[i] = 1;
      chain.push_back(i);
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int parent = node_parent_[*it];
      global_[*it] =
          (parent >= 0 ? global_[parent] : Mat4::Identity()) * node_local_matrix(gltf_.nodes[*it]);
      state[*it] = 2;
    }
  }
}

void HumanModelLoader::add_primitive(const tinygltf::Primitive& prim,
                                     const std::vector<Mat4>& skin_mats,
                                     const std::vector<int>& skin_to_joint, int rigid_joint,
                                     const Mat4& rigid_world, const std::string& mesh_name,
                                     const std::string& field) {
  if (prim.mode != TINYGLTF_MODE_TRIANGLES) {
    fail(field + "/mode",
         "only triangle primitives are supported (mode " + std::to_string(prim.mode) + ")");
  }
  auto attr = [&](const char* name) {
    auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  if (attr("POSITION") < 0) fail(field + "/attributes", "primitive has no POSITION");
  {
    // glTF positions are floats unless KHR_mesh_quantization says otherwise; integer
    // positions read as normalised values would make a human a few units tall and fail
    // much later with a misleading message.
    const int index = attr("POSITION");
    if (index < static_cast<int>(gltf_.accessors.size()) &&
        gltf_.accessors[index].componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
      fail(field + "/attributes/POSITION",
           "positions must be FLOAT (componentType 5126), got componentType " +
               std::to_string(gltf_.accessors[index].componentType) +
               " (quantized meshes, KHR_mesh_quantization, are not supported)");
  }
  const std::vector<float> pos = read_accessor(attr("POSITION"), 3, field + "/attributes/POSITION");
  const size_t nv = pos.size() / 3;
  if (!std::all_of(pos.begin(), pos.end(), [](float x) { return std::isfinite(x); }))
    fail(field + "/attributes/POSITION", "positions must be finite numbers");
  std::vector<float> nrm, uv, jts, wts;
  if (attr("NORMAL") >= 0) nrm = read_accessor(attr("NORMAL"), 3, field + "/attributes/NORMAL");
  if (attr("TEXCOORD_0") >= 0) {
    uv = read_accessor(attr("TEXCOORD_0"), 2, field + "/attributes/TEXCOORD_0");
  }
  const bool skinned = rigid_joint < 0;
  if (skinned) {
    if (attr("JOINTS_0") < 0 || attr("WEIGHTS_0") < 0) {
      fail(field + "/attributes", "skinned primitive has no JOINTS_0/WEIGHTS_0");
    }
    jts = read_accessor(attr("JOINTS_0"), 4, field + "/attributes/JOINTS_0", false);
    wts = read_accessor(attr("WEIGHTS_0"), 4, field + "/attributes/WEIGHTS_0");
    if (attr("WEIGHTS_1") >= 0) {
      const std::vector<float> w1 =
          read_accessor(attr("WEIGHTS_1"), 4, field + "/attributes/WEIGHTS_1");
      if (std::any_of(w1.begin(), w1.end(), [](float w) { return w > 1e-4f; })) {
        fail(field + "/attributes/WEIGHTS_1",
             "more than 4 joint influences per vertex are not supported (limit the "
             "influences to 4 when exporting)");
      }
    }
    if (jts.size() != nv * 4 || wts.size() != nv * 4) {
      fail(field + "/attributes", "JOINTS_0/WEIGHTS_0 count differs from POSITION");
    }
  }
  if (!nrm.empty() && nrm.size() != nv * 3)
    fail(field + "/attributes/NORMAL", "count differs from POSITION");
  if (!uv.empty() && uv.size() != nv * 2)
    fail(field + "/attributes/TEXCOORD_0", "count differs from POSITION");

  std::vector<uint32_t> idx;
  if (prim.indices >= 0) {
    for (float f : read_accessor(prim.indices, 1, field + "/indices", false)) {
      if (!(f >= 0.0f && f < static_cast<float>(nv)))
        fail(field + "/indices", "index out of range");
      idx.push_back(static_cast<uint32_t>(f));
    }
  } else {
    for (size_t i = 0; i < nv; ++i) idx.push_back(static_cast<uint32_t>(i));
  }
  if (idx.size() % 3) fail(field + "/indices", "index count is not a multiple of 3");
  for (uint32_t i : idx)
    if (i >= nv) fail(field + "/indices", "index out of range");

  // Surface.
  HumanSurface surface;
  std::string mat_name;
  Eigen::Vector3f color(0.5f, 0.5f, 0.5f);
  if (prim.material >= 0 && prim.material < static_cast<int>(gltf_.materials.size())) {
    const tinygltf::Material& m = gltf_.materials[prim.material];
    mat_name = m.name;
    const auto& f = m.pbrMetallicRoughness.baseColorFactor;
    if (f.size() >= 3) color = Eigen::Vector3f(f[0], f[1], f[2]);
  }
  surface.name = mat_name.empty() ? mesh_name : mat_name;
  surface.part = body_part_from_name(mat_name);
  if (surface.part == BodyPart::kOther) surface.part = body_part_from_name(mesh_name);
  surface.own_material.albedo = color;
  surface.own_material.albedo2 = color;
  if (out_.surfaces_.size() >= std::numeric_limits<uint16_t>::max())
    fail(field, "more than 65535 primitives");
  const uint16_t surface_index = static_cast<uint16_t>(out_.surfaces_.size());
  out_.surfaces_.push_back(surface);

  const uint32_t base = static_cast<uint32_t>(world_pos_.size());
  for (size_t v = 0; v < nv; ++v) {
    const Eigen::Vector4d p(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2], 1.0);
    Vec3 n = Vec3::Zero();
    if (!nrm.empty()) n = Vec3(nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]);
    std::array<uint16_t, 4> js{0, 0, 0, 0};
    std::array<float, 4> ws{0, 0, 0, 0};
    Mat4 m = Mat4::Zero();
    if (skinned) {
      float sum = 0;
      for (int k = 0; k < 4; ++k) {
        const float w = wts[4 * v + k];
        if (!std::isfinite(w))
          fail(field + "/attributes/WEIGHTS_0", "weights must be finite numbers");
        if (w <= 0.0f) continue;
        const float jf = jts[4 * v + k];
        if (!(jf >= 0.0f && jf < static_cast<float>(skin_to_joint.size()))) {
          fail(field + "/attributes/JOINTS_0", "joint index out of the skin's range");
        }
        const int sj = static_cast<int>(jf);
        js[k] = static_cast<uint16_t>(skin_to_joint[sj]);
        ws[k] = w;
        sum += w;
        m += w * skin_mats[sj];
      }
      if (sum <= 0.0f) {
        fail(field + "/attributes/WEIGHTS_0", "vertex " + std::to_string(v) + " has no weight");
      }
      for (float& w : ws) w /= sum;
      m /= sum;
    } else {
      js[0] = static_cast<uint16_t>(rigid_joint);
      ws[0] = 1.0f;
      m = rigid_world;
    }
    world_pos_.push_back((m * p).head<3>());
    world_nrm_.push_back(m.topLeftCorner<3, 3>().inverse().transpose() * n);
    out_.uvs_.push_back(uv.empty() ? Eigen::Vector2f::Zero()
                                   : Eigen::Vector2f(uv[2 * v], uv[2 * v + 1]));
    out_.skin_joints_.push_back(js);
    out_.skin_weights_.push_back(ws);
  }
  for (size_t t = 0; t < idx.size(); t += 3) {
    for (int k = 0; k < 3; ++k) out_.indices_.push_back(base + idx[t + k]);
    out_.triangle_surface_.push_back(surface_index);
  }
  if (nrm.empty()) {  // area-weighted face normals
    for (size_t t = 0; t < idx.size(); t += 3) {
      const Vec3& a = world_pos_[base + idx[t]];
      const Vec3 n = (world_pos_[base + idx[t + 1]] - a).cross(world_pos_[base + idx[t + 2]] - a);
      for (int k = 0; k < 3; ++k) world_nrm_[base + idx[t + k]] += n;
    }
  }
}

HumanModel HumanModelLoader::load() {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  loader.SetFsCallbacks({&file_exists, &path_as_written, &read_buffer_file, nullptr, nullptr});
  std::string err, warn;
  // tinygltf reads the JSON recursively ("extras"); refuse absurd nesting first. A GLB
  // holds its JSON in the first chunk, after a 20-byte header.
  const bool glb = bytes_.size() >= 4 && bytes_.compare(0, 4, "glTF") == 0;
  if (glb) {
    if (bytes_.size() < 20) fail("", "truncated GLB file (no JSON chunk)");
    uint32_t json_length = 0;
    std::memcpy(&json_length, bytes_.data() + 12, 4);
    check_json_depth(bytes_.substr(20, std::min<size_t>(json_length, bytes_.size() - 20)), file_);
  } else {
    check_json_depth(bytes_, file_);
  }
  const std::string base_dir = base_dir_.string();
  const bool ok =
      glb ? loader.LoadBinaryFromMemory(&gltf_, &err, &warn,
                                        reinterpret_cast<const unsigned char*>(bytes_.data()),
                                        static_cast<unsigned int>(bytes_.size()), base_dir)
          : loader.LoadASCIIFromString(&gltf_, &err, &warn, bytes_.data(),
                                       static_cast<unsigned int>(bytes_.size()), base_dir);
  if (!ok) {
    const bool buffer = err.find("buffer") != std::string::npos ||
                        err.find(".bin") != std::string::npos ||
                        err.find("File not found") != std::string::npos;
    fail(buffer ? "buffers" : "",
         std::string(buffer ? "missing or unreadable buffer: " : "invalid glTF: ") +
             (err.empty() ? warn : err));
  }
  out_.name_ = std::filesystem::path(file_).stem().string();
  compute_globals();

  // Joints: the union of all skins' joints, parented to their nearest joint ancestor.
  std::vector<int> skinned_nodes;
  for (size_t i = 0; i < gltf_.nodes.size(); ++i) {
    const auto& n = gltf_.nodes[i];
    if (n.mesh >= 0 && n.skin >= 0) skinned_nodes.push_back(static_cast<int>(i));
  }
  if (gltf_.skins.empty() || skinned_nodes.empty()) {
    fail("skins", "no skin: a rigged humanoid needs a skinned mesh with Mixamo-named joints");
  }
  for (size_t s = 0; s < gltf_.skins.size(); ++s) {
    for (int node : gltf_.skins[s].joints) {
      if (node < 0 || node >= static_cast<int>(gltf_.nodes.size())) {
        fail("skins/" + std::to_string(s) + "/joints", "joint node out of range");
      }
      if (node_to_joint_.count(node)) continue;
      node_to_joint_[node] = static_cast<int>(out_.joints_.size());
      HumanJoint j;
      j.name = strip_joint_prefix(gltf_.nodes[node].name);
      out_.joints_.push_back(j);
    }
  }
  if (out_.joints_.size() > std::numeric_limits<uint16_t>::max())
    fail("skins", "more than 65535 joints");
  for (const auto& [node, joint] : node_to_joint_) {
    for (int p = node_parent_[node]; p >= 0; p = node_parent_[p]) {
      auto it = node_to_joint_.find(p);
      if (it != node_to_joint_.end()) {
        out_.joints_[joint].parent = it->second;
        break;
      }
    }
  }
  // Parents must precede children so posing can run in index order: reorder.
  {
    std::vector<int> order, state(out_.joints_.size(), 0), chain;
    for (size_t start = 0; start < out_.joints_.size(); ++start) {
      chain.clear();
      for (int j = static_cast<int>(start); j >= 0 && !state[j]; j = out_.joints_[j].parent) {
        state[j] = 1;
        chain.push_back(j);
      }
      order.insert(order.end(), chain.rbegin(), chain.rend());
    }
    std::vector<int> new_index(order.size());
    for (size_t k = 0; k < order.size(); ++k) new_index[order[k]] = static_cast<int>(k);
    std::vector<HumanJoint> joints(order.size());
    for (size_t k = 0; k < order.size(); ++k) {
      joints[k] = out_.joints_[order[k]];
      if (joints[k].parent >= 0) joints[k].parent = new_index[joints[k].parent];
    }
    out_.joints_ = joints;
    for (auto& [node, joint] : node_to_joint_) joint = new_index[joint];
  }
  std::vector<std::string> missing;
  for (int m = 0; m < kNumMixamoJoints; ++m) {
    out_.mixamo_index_[m] = -1;
    for (size_t j = 0; j < out_.joints_.size(); ++j) {
      if (out_.joints_[j].name == mixamo_joint_names()[m])
        out_.mixamo_index_[m] = static_cast<int>(j);
    }
    if (out_.mixamo_index_[m] < 0) missing.push_back(std::string(mixamo_joint_names()[m]));
  }
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    fail("skins/0/joints", "missing required joints: " + list +
                               " (Mixamo names, with or without the \"mixamorig:\" prefix)");
  }

  // Geometry in glTF world space at the file's rest pose.
  for (int node : skinned_nodes) {
    const auto& n = gltf_.nodes[node];
    if (n.mesh >= static_cast<int>(gltf_.meshes.size())) fail("nodes", "mesh index out of range");
    if (n.skin >= static_cast<int>(gltf_.skins.size())) fail("nodes", "skin index out of range");
    const tinygltf::Skin& skin = gltf_.skins[n.skin];
    const std::string skin_field = "skins/" + std::to_string(n.skin);
    std::vector<float> ibm;
    if (skin.inverseBindMatrices >= 0) {
      ibm = read_accessor(skin.inverseBindMatrices, 16, skin_field + "/inverseBindMatrices");
      if (ibm.size() != skin.joints.size() * 16) {
        fail(skin_field + "/inverseBindMatrices", "count differs from the joint count");
      }
    }
    std::vector<Mat4> mats;
    std::vector<int> to_joint;
    for (size_t k = 0; k < skin.joints.size(); ++k) {
      Mat4 inv = Mat4::Identity();
      if (!ibm.empty()) {
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) inv(r, c) = ibm[16 * k + 4 * c + r];
      }
      mats.push_back(global_[skin.joints[k]] * inv);
      to_joint.push_back(node_to_joint_.at(skin.joints[k]));
    }
    const auto& mesh = gltf_.meshes[n.mesh];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      add_primitive(mesh.primitives[p], mats, to_joint, -1, Mat4::Identity(),
                    mesh.name.empty() ? n.name : mesh.name,
                    "meshes/" + std::to_string(n.mesh) + "/primitives/" + std::to_string(p));
    }
  }
  // Unskinned meshes parented under a joint (a hat on the head bone) ride rigidly.
  for (size_t i = 0; i < gltf_.nodes.size(); ++i) {
    const auto& n = gltf_.nodes[i];
    if (n.mesh < 0 || n.skin >= 0 || n.mesh >= static_cast<int>(gltf_.meshes.size())) continue;
    int joint = -1;
    for (int p = static_cast<int>(i); p >= 0 && joint < 0; p = node_parent_[p]) {
      auto it = node_to_joint_.find(p);
      if (it != node_to_joint_.end()) joint = it->second;
    }
    if (joint < 0) continue;  // scenery or a stray mesh: not part of the person
    const auto& mesh = gltf_.meshes[n.mesh];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      add_primitive(mesh.primitives[p], {}, {}, joint, global_[i],
                    mesh.name.empty() ? n.name : mesh.name,
                    "meshes/" + std::to_string(n.mesh) + "/primitives/" + std::to_string(p));
    }
  }
  if (world_pos_.empty()) fail("meshes", "the skinned meshes have no vertices");

  // Body frame: up is glTF +Y; the person's left comes from the skeleton (so a model
  // facing -Z works too); forward = left x up.
  auto joint_world = [&](MixamoJoint m) {
    for (const auto& [node, joint] : node_to_joint_)
      if (joint == out_.mixamo_index_[m]) return Vec3(global_[node].block<3, 1>(0, 3));
    return Vec3(Vec3::Zero());
  };
  const Vec3 up(0, 1, 0);
  Vec3 left = (joint_world(kMxLeftArm) - joint_world(kMxRightArm)) +
              (joint_world(kMxLeftUpLeg) - joint_world(kMxRightUpLeg));
  left -= left.dot(up) * up;
  if (left.norm() < 1e-9) fail("nodes", "left and right joints coincide; cannot tell the facing");
  left.normalize();
  const Vec3 forward = left.cross(up);
  Mat3 body_from_world_rot;
  body_from_world_rot.row(0) = forward;
  body_from_world_rot.row(1) = left;
  body_from_world_rot.row(2) = up;

  // Units: the rest height tells meters from centimeters or millimeters.
  double lo = 1e300, hi = -1e300;
  for (size_t v = 0; v < world_pos_.size(); ++v) {
    lo = std::min(lo, world_pos_[v].dot(up));
  }
  for (size_t t = 0; t < out_.triangle_surface_.size(); ++t) {
    if (out_.surfaces_[out_.triangle_surface_[t]].part == BodyPart::kHat) continue;
    for (int k = 0; k < 3; ++k) hi = std::max(hi, world_pos_[out_.indices_[3 * t + k]].dot(up));
  }
  const double raw_height = hi - lo;
  double unit = 1.0;
  if (raw_height >= 0.4 && raw_height <= 3.0) {
    unit = 1.0;
  } else if (raw_height >= 40 && raw_height <= 300) {
    unit = 0.01;
  } else if (raw_height >= 400 && raw_height <= 3000) {
    unit = 0.001;
  } else if (raw_height > 0) {
    unit = 1.75 / raw_height;  // unknown units: assume an average adult
  } else {
    fail("meshes", "the mesh has no height");
  }
  const Vec3 feet_mid = 0.5 * (joint_world(kMxLeftFoot) + joint_world(kMxRightFoot));
  Vec3 origin_world = feet_mid - feet_mid.dot(up) * up + lo * up;
  auto to_body = [&](const Vec3& w) {
    return Vec3(body_from_world_rot * (w - origin_world) * unit);
  };

  out_.positions_.resize(world_pos_.size());
  out_.normals_.resize(world_pos_.size());
  for (size_t v = 0; v < world_pos_.size(); ++v) {
    out_.positions_[v] = to_body(world_pos_[v]).cast<float>();
    Vec3 n = body_from_world_rot * world_nrm_[v];
    out_.normals_[v] = (n.norm() > 1e-12 ? n.normalized() : Vec3::UnitZ()).cast<float>();
  }
  for (const auto& [node, joint] : node_to_joint_) {
    out_.joints_[joint].rest_position = to_body(global_[node].block<3, 1>(0, 3));
  }
  out_.rest_height_m_ = raw_height * unit;
  out_.triangle_joint_.resize(out_.num_triangles());
  for (size_t t = 0; t < out_.num_triangles(); ++t) {
    std::map<uint16_t, float> weight;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = out_.indices_[3 * t + k];
      for (int i = 0; i < 4; ++i)
        if (out_.skin_weights_[v][i] > 0)
          weight[out_.skin_joints_[v][i]] += out_.skin_weights_[v][i];
    }
    uint16_t best = 0;
    float best_w = -1.0f;
    for (const auto& [joint, w] : weight)  // ascending joint index: ties go to the lower
      if (w > best_w) best = joint, best_w = w;
    out_.triangle_joint_[t] = best;
  }
  out_.coco_anchors_ = compute_coco_anchors(out_);
  return out_;
}

HumanModel HumanModel::load_gltf(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), "", "file not found");
  // glTF JSON and GLB files of humans are a few MB; the cap keeps a wrong path cheap.
  return load_gltf_bytes(read_file_bytes(path, kMaxJsonFileBytes), path.string(),
                         path.parent_path());
}

HumanModel HumanModel::load_gltf_bytes(const std::string& bytes, const std::string& source_name,
                                       const std::filesystem::path& base_dir) {
  if (bytes.empty()) throw InputError(source_name, "", "empty file (not a glTF)");
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    throw InputError(source_name, "", "file too large for a glTF");
  return HumanModelLoader(bytes, source_name, base_dir).load();
}

const std::vector<std::string>& shipped_human_files() {
  static const std::vector<std::string> files = {"human_slim_short.gltf", "human_slim_long.gltf",
                                                 "human_broad_short.gltf", "human_broad_long.gltf"};
  return files;
}

std::filesystem::path shipped_humans_dir(const std::filesystem::path& data_dir) {
  const std::filesystem::path root =
      data_dir.empty() ? std::filesystem::path(CSRD_DEFAULT_DATA_DIR) : data_dir;
  return root / "assets" / "humans";
}

std::vector<HumanModel> load_shipped_humans(const std::filesystem::path& data_dir) {
  std::vector<HumanModel> models;
  for (const auto& f : shipped_human_files()) {
    models.push_back(HumanModel::load_gltf(shipped_humans_dir(data_dir) / f));
  }
  return models;
}

}  // namespace csrd
