#include "assets/appearance.h"

#include <gtest/gtest.h>

#include <set>
#include <tuple>

#include "core/error.h"

namespace csrd {
namespace {

bool same(const Appearance& a, const Appearance& b) {
  return a.base_model == b.base_model && a.skin == b.skin && a.hair == b.hair &&
         a.upper == b.upper && a.lower == b.lower && a.shoes == b.shoes && a.eyes == b.eyes &&
         a.has_hat == b.has_hat && a.hat == b.hat && a.has_bag == b.has_bag && a.bag == b.bag &&
         a.height_m == b.height_m && a.build == b.build && a.lookalike_of == b.lookalike_of;
}

double luminance(const Material& m) {
  return 0.2126 * m.albedo.x() + 0.7152 * m.albedo.y() + 0.0722 * m.albedo.z();
}

TEST(Appearance, Deterministic) {
  AppearanceConfig c;
  c.seed = 7;
  const AppearanceModel a(c), b(c);
  for (int i = 0; i < c.num_identities; i += 37)
    EXPECT_TRUE(same(a.appearance(i), b.appearance(i)));
  c.seed = 8;
  const AppearanceModel other(c);
  int differ = 0;
  for (int i = 0; i < 100; ++i) differ += !same(a.appearance(i), other.appearance(i));
  EXPECT_GT(differ, 95);
}

TEST(Appearance, ManyDistinctIdentitiesInRange) {
  const AppearanceModel model(AppearanceConfig{});
  EXPECT_EQ(model.num_identities(), 1266);
  std::vector<Appearance> all;
  for (int i = 0; i < model.num_identities(); ++i) all.push_back(model.appearance(i));
  std::set<std::tuple<float, float, float, float, float, float, double>> keys;
  for (const auto& a : all) {
    EXPECT_EQ(a.identity, &a - all.data());
    EXPECT_GE(a.base_model, 0);
    EXPECT_LT(a.base_model, 4);
    EXPECT_GE(a.height_m, 1.5);
    EXPECT_LE(a.height_m, 1.95);
    EXPECT_GE(a.build, -1.0);
    EXPECT_LE(a.build, 1.0);
    for (const Material* m :
         {&a.skin, &a.hair, &a.upper, &a.lower, &a.shoes, &a.eyes, &a.hat, &a.bag}) {
      EXPECT_TRUE((m->albedo.array() >= 0).all() && (m->albedo.array() <= 1).all());
    }
    keys.insert({a.upper.albedo.x(), a.upper.albedo.y(), a.lower.albedo.x(), a.lower.albedo.z(),
                 a.skin.albedo.x(), a.hair.albedo.x(), a.height_m});
  }
  EXPECT_GE(keys.size(), 1000u);
  EXPECT_THROW(model.appearance(-1), InputError);
  EXPECT_THROW(model.appearance(1266), InputError);
}

TEST(Appearance, RealisticDistribution) {
  const AppearanceModel model(AppearanceConfig{});
  const int n = model.num_identities();
  int trims = 0, contrast_trims = 0;
  int hats = 0, bags = 0, dark_upper = 0, bright_upper = 0, denim = 0, solid = 0, patterned = 0;
  double skin_lo = 1, skin_hi = 0;
  std::set<int> bases;
  for (int i = 0; i < n; ++i) {
    const Appearance a = model.appearance(i);
    hats += a.has_hat, bags += a.has_bag;
    trims += a.has_trim;
    contrast_trims += a.has_trim && std::abs(luminance(a.trim) - luminance(a.upper)) > 0.15;
    dark_upper += luminance(a.upper) < 0.06;
    const Eigen::Vector3f c = a.upper.albedo;
    bright_upper += (c.maxCoeff() - c.minCoeff()) > 0.4;  // saturated and light
    denim += a.lower.pattern == Pattern::kDenim;
    solid += a.upper.pattern == Pattern::kSolid;
    patterned += a.upper.pattern == Pattern::kStripes || a.upper.pattern == Pattern::kChecks;
    skin_lo = std::min(skin_lo, luminance(a.skin));
    skin_hi = std::max(skin_hi, luminance(a.skin));
    bases.insert(a.base_model);
  }
  EXPECT_NEAR(hats / double(n), 0.15, 0.05);
  EXPECT_NEAR(bags / double(n), 0.20, 0.05);
  EXPECT_NEAR(trims / double(n), 0.85, 0.04);
  EXPECT_GT(contrast_trims / double(trims), 0.3);  // a front panel that shows
  EXPECT_GT(dark_upper / double(n), 0.3);
  EXPECT_LT(bright_upper / double(n), 0.15);
  EXPECT_GT(denim / double(n), 0.2);
  EXPECT_GT(solid / double(n), 0.65);
  EXPECT_GT(patterned / double(n), 0.1);
  EXPECT_LT(skin_lo, 0.06);  // dark skin tones (linear luminance)
  EXPECT_GT(skin_hi, 0.5);   // and light ones
  EXPECT_EQ(bases.size(), 4u);
}

TEST(Appearance, LookalikeShare) {
  for (double share : {0.0, 0.15, 0.5}) {
    AppearanceConfig c;
    c.lookalike_share = share;
    const AppearanceModel model(c);
    int lookalikes = 0;
    for (int i = 0; i < c.num_identities; ++i) {
      const Appearance a = model.appearance(i);
      if (a.lookalike_of < 0) continue;
      ++lookalikes;
      ASSERT_LT(a.lookalike_of, i);
      const Appearance s = model.appearance(a.lookalike_of);
      if (s.lookalike_of >= 0) continue;  // its draw was overridden too
      // Clothing nearly the same colour, not identical.
      EXPECT_LT((a.upper.albedo - s.upper.albedo).norm(), 0.05);
      EXPECT_LT((a.lower.albedo - s.lower.albedo).norm(), 0.05);
      EXPECT_EQ(a.upper.pattern, s.upper.pattern);
      EXPECT_EQ(a.has_hat, s.has_hat);
    }
    EXPECT_NEAR(lookalikes / double(c.num_identities), share, 0.035) << share;
  }
}

TEST(Appearance, PoolsSplitTheIdentitiesAndLookalikesCopyWithinTheirPool) {
  AppearanceConfig c;
  c.lookalike_share = 0.5;
  c.train_identities = 633;
  const AppearanceModel model(c);
  EXPECT_EQ(model.pool(false).begin, 0);
  EXPECT_EQ(model.pool(false).end, 633);
  EXPECT_EQ(model.pool(true).begin, 633);
  EXPECT_EQ(model.pool(true).end, 1266);
  int lookalikes = 0;
  for (int i = 0; i < c.num_identities; ++i) {
    const int source = model.appearance(i).lookalike_of;
    if (source < 0) continue;
    ++lookalikes;
    EXPECT_TRUE(model.pool_of(i).contains(source)) << i << " copies " << source;
  }
  EXPECT_GT(lookalikes, 500);
  EXPECT_LT(model.appearance(633).lookalike_of, 0);  // a pool's first has no one to copy
  // One pool: the whole range, as before pools existed.
  c.train_identities = 0;
  const AppearanceModel one(c);
  EXPECT_EQ(one.pool(true).begin, 0);
  EXPECT_EQ(one.pool(false).end, 1266);
}

TEST(Appearance, BadConfig) {
  AppearanceConfig c;
  c.lookalike_share = 1.5;
  EXPECT_THROW(AppearanceModel{c}, InputError);
  c.lookalike_share = 0.1;
  c.train_identities = c.num_identities;  // no test pool left
  EXPECT_THROW(AppearanceModel{c}, InputError);
  c.train_identities = 0;
  c.num_identities = 0;
  EXPECT_THROW(AppearanceModel{c}, InputError);
}

}  // namespace
}  // namespace csrd
