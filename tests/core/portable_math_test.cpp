// The libm functions whose glibc kernels depend on the CPU resolve to SLEEF's portable
// kernels in csrd's binaries (core/portable_math.cpp), bit for bit.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <sleef.h>

#include <cmath>
#include <cstring>
#include <random>

namespace csrd {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Calls through a volatile pointer so the compiler cannot fold or inline them.
template <class F>
F opaque(F f) {
  volatile F p = f;
  return p;
}

TEST(PortableMath, LibmSymbolsAreSleefPortableKernels) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wide(-50.0, 50.0), unit(-1.0, 1.0), pos(1e-6, 1e3);
  auto* sin_ = opaque<double (*)(double)>(&::sin);
  auto* cos_ = opaque<double (*)(double)>(&::cos);
  auto* exp_ = opaque<double (*)(double)>(&::exp);
  auto* log_ = opaque<double (*)(double)>(&::log);
  auto* atan2_ = opaque<double (*)(double, double)>(&::atan2);
  auto* pow_ = opaque<double (*)(double, double)>(&::pow);
  auto* asin_ = opaque<double (*)(double)>(&::asin);
  auto* sinf_ = opaque<float (*)(float)>(&::sinf);
  auto* expf_ = opaque<float (*)(float)>(&::expf);
  int mismatches = 0;
  for (int i = 0; i < 20000; ++i) {
    const double x = wide(rng), u = unit(rng), p = pos(rng);
    mismatches += !same_bits(sin_(x), Sleef_sind1_u10purec(x));
    mismatches += !same_bits(cos_(x), Sleef_cosd1_u10purec(x));
    mismatches += !same_bits(exp_(x), Sleef_expd1_u10purec(x));
    mismatches += !same_bits(log_(p), Sleef_logd1_u10purec(p));
    mismatches += !same_bits(atan2_(x, u), Sleef_atan2d1_u10purec(x, u));
    mismatches += !same_bits(pow_(p, u), Sleef_powd1_u10purec(p, u));
    mismatches += !same_bits(asin_(u), Sleef_asind1_u10purec(u));
    mismatches += sinf_(static_cast<float>(x)) != Sleef_sinf1_u10purec(static_cast<float>(x));
    mismatches += expf_(static_cast<float>(u)) != Sleef_expf1_u10purec(static_cast<float>(u));
  }
  EXPECT_EQ(mismatches, 0);
}

// The kernels are as accurate as libm's: within 1 ulp of glibc's own sin (found past
// the interposed symbol with RTLD_NEXT) and exactly right at a few known values.
TEST(PortableMath, AccurateLikeLibm) {
  auto* libm_sin = reinterpret_cast<double (*)(double)>(dlsym(RTLD_NEXT, "sin"));
  ASSERT_NE(libm_sin, nullptr);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> wide(-100.0, 100.0);
  for (int i = 0; i < 20000; ++i) {
    const double x = wide(rng), a = ::sin(x), b = libm_sin(x);
    EXPECT_LE(std::abs(a - b), std::abs(std::nextafter(b, 2.0 * b + 1.0) - b) * 1.0001) << x;
  }
  EXPECT_EQ(::cos(0.0), 1.0);
  EXPECT_EQ(::exp(0.0), 1.0);
  EXPECT_EQ(::log(1.0), 0.0);
  EXPECT_EQ(::pow(2.0, 10.0), 1024.0);
  EXPECT_TRUE(std::isnan(::log(-1.0)));
}

}  // namespace
}  // namespace csrd
