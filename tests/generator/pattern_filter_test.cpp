// Pattern filtering by the pixel footprint's extent along u and along v: a pattern is
// averaged along the axis where the footprint covers its period and kept sharp along
// the other; the isotropic width is the same as equal extents.
#include <gtest/gtest.h>

#include "generator/shading.h"

namespace csrd {
namespace {

Material stripes() {
  Material m;
  m.pattern = Pattern::kStripes;  // stripes over v: colour varies with v only
  m.albedo = Rgb(1, 1, 1);
  m.albedo2 = Rgb(0, 0, 0);
  m.pattern_scale = 10.0f;  // 10 cm period
  return m;
}

TEST(PatternFilter, AveragesOnlyAlongTheAxisTheFootprintCovers) {
  const Material m = stripes();
  // The pulse (albedo2, black) covers the first half of each period.
  const Eigen::Vector2f in_white(0.3f, 0.075f), in_black(0.3f, 0.025f);
  // A long extent along u (the stripes' own direction) changes nothing.
  const Eigen::Vector2f long_u(1.0f, 0.001f);
  EXPECT_NEAR(pattern_albedo(m, in_white, long_u).x(), 1.0f, 1e-5f);
  EXPECT_NEAR(pattern_albedo(m, in_black, long_u).x(), 0.0f, 1e-5f);
  // Spanning whole periods along v gives the mean, wherever the pixel lies.
  const Eigen::Vector2f long_v(0.001f, 0.2f);
  EXPECT_NEAR(pattern_albedo(m, in_white, long_v).x(), 0.5f, 1e-4f);
  EXPECT_NEAR(pattern_albedo(m, in_black, long_v).x(), 0.5f, 1e-4f);
  // The isotropic overload is the equal-extent case, bit for bit.
  for (float fp : {0.0f, 0.01f, 0.04f, 0.3f})
    for (const Eigen::Vector2f& uv : {in_white, in_black, Eigen::Vector2f(1.234f, -0.77f)})
      EXPECT_EQ(pattern_albedo(m, uv, fp), pattern_albedo(m, uv, Eigen::Vector2f(fp, fp)));
}

TEST(PatternFilter, PavingJointsSurviveAnObliqueFootprintAcrossThem) {
  Material m;
  m.pattern = Pattern::kPaving;
  m.pattern_scale = 2.0f;  // 50 cm slabs, 12 mm joints at u = 0 and v = 0
  m.albedo = Rgb(0.8f, 0.8f, 0.8f);
  m.albedo2 = Rgb(0.2f, 0.2f, 0.2f);
  // On the joint along v (u = 0.003 m), the footprint long along v and short across the
  // joint keeps it dark; the same area spread isotropically washes it out.
  const Eigen::Vector2f on_joint(0.003f, 0.21f);
  const float sharp = pattern_albedo(m, on_joint, Eigen::Vector2f(0.004f, 0.08f)).x();
  const float iso = pattern_albedo(m, on_joint, 0.018f).x();  // geometric mean of the two
  const float slab = pattern_albedo(m, Eigen::Vector2f(0.2f, 0.21f), 0.004f).x();
  EXPECT_LT(sharp, iso);
  EXPECT_LT(sharp, 0.5f * slab);
}

}  // namespace
}  // namespace csrd
