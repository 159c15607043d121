// What each identity looks like: which base humanoid, its body, and the materials of
// skin, hair, garments and accessories. A pure function of (config, identity) drawn
// from csrd::Rng streams, so an identity looks the same in every frame and build.
#pragma once

#include <cstdint>

#include "core/material.h"

namespace csrd {

struct AppearanceConfig {
  int num_identities = 1266;      // PersonX has 1,266
  double lookalike_share = 0.15;  // identities that copy another's clothing colours
  uint64_t seed = 0;
  int num_base_models = 4;  // shipped base humanoids (shipped_human_files())
  // Identities [0, train_identities) form the train pool, the rest the test pool, so the
  // two splits show disjoint people as a re-id benchmark's do; 0 = one pool for both.
  int train_identities = 0;
};

// A contiguous range [begin, end) of identities.
struct IdentityPool {
  int begin = 0, end = 0;
  int size() const { return end - begin; }
  bool contains(int identity) const { return identity >= begin && identity < end; }
};

struct Appearance {
  int identity = 0;
  int base_model = 0;  // index into the shipped base humanoids
  Material skin, hair, upper, lower, shoes, eyes;
  bool has_hat = false;
  Material hat;
  bool has_bag = false;
  Material bag;
  bool has_trim = false;  // a front panel on the shirt (placket, zip, open jacket's shirt)
  Material trim;
  double height_m = 1.7;
  double build = 0.0;     // -1 slim .. +1 heavy
  int lookalike_of = -1;  // identity whose clothing this one copies, -1 if none
};

class AppearanceModel {
 public:
  explicit AppearanceModel(const AppearanceConfig& config);
  // identity in [0, num_identities); throws InputError outside.
  Appearance appearance(int identity) const;
  int num_identities() const { return config_.num_identities; }
  // The identities frames of a split draw from; test == false is the train split.
  IdentityPool pool(bool test) const;
  // The pool holding an identity (look-alikes copy only within it, so a look-alike and
  // its original can meet in one frame).
  IdentityPool pool_of(int identity) const;
  const AppearanceConfig& config() const { return config_; }

 private:
  Appearance draw(int identity) const;  // the independent draw, before look-alikes
  AppearanceConfig config_;
};

// sRGB (0..1 per channel, as colour pickers show) to the linear RGB of Material.
Eigen::Vector3f srgb_to_linear(float r, float g, float b);

}  // namespace csrd
