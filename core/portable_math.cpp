// The same transcendental results on every x86-64 CPU. glibc's libm picks its kernels at
// run time (ifunc): on a CPU with FMA/AVX2, sin, cos, exp, log, pow, atan2 and their
// float versions run other code than on one without, and about one call in 1,500 then
// differs in the last bit. This file defines those libm symbols itself, as SLEEF's
// portable-C kernels (no FMA, no run-time dispatch). It is linked as an object into
// every csrd binary (core/CMakeLists.txt), so the linker takes these definitions over
// libm's, and shared libraries loaded with the binary bind to them too.
#include <sleef.h>

// No <cmath> here: these are the definitions of its C functions. The u10 kernels are
// within 1 ulp, like glibc's.
extern "C" {

double sin(double x) noexcept { return Sleef_sind1_u10purec(x); }
double cos(double x) noexcept { return Sleef_cosd1_u10purec(x); }
void sincos(double x, double* s, double* c) noexcept {
  const Sleef_double_2 r = Sleef_sincosd1_u10purec(x);
  *s = r.x;
  *c = r.y;
}
double tan(double x) noexcept { return Sleef_tand1_u10purec(x); }
double asin(double x) noexcept { return Sleef_asind1_u10purec(x); }
double acos(double x) noexcept { return Sleef_acosd1_u10purec(x); }
double atan(double x) noexcept { return Sleef_atand1_u10purec(x); }
double atan2(double y, double x) noexcept { return Sleef_atan2d1_u10purec(y, x); }
double exp(double x) noexcept { return Sleef_expd1_u10purec(x); }
double expm1(double x) noexcept { return Sleef_expm1d1_u10purec(x); }
double log(double x) noexcept { return Sleef_logd1_u10purec(x); }
double log2(double x) noexcept { return Sleef_log2d1_u10purec(x); }
double pow(double x, double y) noexcept { return Sleef_powd1_u10purec(x, y); }

float sinf(float x) noexcept { return Sleef_sinf1_u10purec(x); }
float cosf(float x) noexcept { return Sleef_cosf1_u10purec(x); }
void sincosf(float x, float* s, float* c) noexcept {
  const Sleef_float_2 r = Sleef_sincosf1_u10purec(x);
  *s = r.x;
  *c = r.y;
}
float atan2f(float y, float x) noexcept { return Sleef_atan2f1_u10purec(y, x); }
float expf(float x) noexcept { return Sleef_expf1_u10purec(x); }
float exp2f(float x) noexcept { return Sleef_exp2f1_u10purec(x); }
float logf(float x) noexcept { return Sleef_logf1_u10purec(x); }
float log2f(float x) noexcept { return Sleef_log2f1_u10purec(x); }
float powf(float x, float y) noexcept { return Sleef_powf1_u10purec(x, y); }

}  // extern "C"
