#include "ilogmr/kernels.hpp"

// Two versions of each kernel on x86-64 Linux with GCC (see kernels.hpp): the baseline and AVX2 (no
// FMA). Clang 14 accepts the attribute but emits one version: it is left to the baseline there.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(ILOGMR_NO_TARGET_CLONES)
#define ILOGMR_CLONES __attribute__((target_clones("avx2", "default")))
// x86-64-v3 (AVX2 and FMA) for the E- and M-step kernels: a product and a sum contract into one
// fused multiply-add there (one rounding instead of two); the baseline has no FMA instruction.
#define ILOGMR_CLONES_FMA __attribute__((target_clones("arch=x86-64-v3", "default"), optimize("fp-contract=fast")))
#else
#define ILOGMR_CLONES
#define ILOGMR_CLONES_FMA
#endif
#if defined(__GNUC__) || defined(__clang__)
#define ILOGMR_INLINE inline __attribute__((always_inline))  // compiled into each clone's own ISA
#else
#define ILOGMR_INLINE inline
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "ilogmr/fixed_dim.hpp"

namespace ilogmr::kernels {
namespace {

using Index = Eigen::Index;
// 4 lanes of doubles (GCC/Clang vector extension): lane-wise IEEE operations, one AVX2 register
// or two SSE2 ones. A block of kBlock = 8 points is a pair of them (lo: points 0-3, hi: 4-7).
typedef double V4 __attribute__((vector_size(4 * sizeof(double))));
struct V8 {
  V4 lo, hi;
};

ILOGMR_INLINE void load(V8& v, const double* p) {
  std::memcpy(&v.lo, p, sizeof v.lo);
  std::memcpy(&v.hi, p + 4, sizeof v.hi);
}
ILOGMR_INLINE void store(double* p, const V8& v) {
  std::memcpy(p, &v.lo, sizeof v.lo);
  std::memcpy(p + 4, &v.hi, sizeof v.hi);
}
// w = 0 + a z: with fused multiply-adds every product of a whitening then fuses with the sum it
// enters, the same way in every code path (a bare first product could fuse with either operand).
ILOGMR_INLINE void set_mul(V8& w, double a, const V8& z) {
  w.lo = 0.0 + a * z.lo;
  w.hi = 0.0 + a * z.hi;
}
ILOGMR_INLINE void add_mul(V8& w, double a, const V8& z) {  // w += a z
  w.lo += a * z.lo;
  w.hi += a * z.hi;
}
ILOGMR_INLINE void sub_sq(V8& acc, V8& w, double off) {  // w -= off; acc += w^2
  w.lo -= off;
  w.hi -= off;
  acc.lo += w.lo * w.lo;
  acc.hi += w.hi * w.hi;
}

// Row i of the whitening of kBlock points, alone (the last row when rows is odd).
ILOGMR_INLINE void whiten_row(const double* z, Index ldz, int i, const double* P, Index ldp, const double* off, V8& acc,
                              double* u, Index ldu) {
  V8 zt, w;
  load(zt, z);
  set_mul(w, P[i], zt);
  for (int t = 1; t <= i; ++t) {
    load(zt, z + t * ldz);
    add_mul(w, P[i + t * ldp], zt);
  }
  sub_sq(acc, w, off[i]);
  if (u != nullptr) store(u + i * ldu, w);
}

// whiten_rows for kBlock points, two rows at a time (each z_t loaded once for both); `nrows` is
// an int or a std::integral_constant (with_fixed_dim: the loops then unroll).
template <class Rows>
ILOGMR_INLINE void whiten_block(const double* z, Index ldz, Rows nrows, const double* P, Index ldp, const double* off,
                                double* sq, double* u, Index ldu) {
  const int rows = nrows;
  V8 acc{}, zt, w0, w1;
  int i = 0;
#pragma GCC unroll 6
  for (; i + 1 < rows; i += 2) {
    const double* pi = P + i;  // P(i, t) = pi[t ldp], P(i + 1, t) = pi[t ldp + 1]
    load(zt, z);
    set_mul(w0, pi[0], zt);
    set_mul(w1, pi[1], zt);
#pragma GCC unroll 12
    for (int t = 1; t <= i; ++t) {
      load(zt, z + t * ldz);
      add_mul(w0, pi[t * ldp], zt);
      add_mul(w1, pi[t * ldp + 1], zt);
    }
    load(zt, z + (i + 1) * ldz);
    add_mul(w1, pi[(i + 1) * ldp + 1], zt);
    sub_sq(acc, w0, off[i]);
    sub_sq(acc, w1, off[i + 1]);
    if (u != nullptr) {
      store(u + i * ldu, w0);
      store(u + (i + 1) * ldu, w1);
    }
  }
  if (i < rows) whiten_row(z, ldz, i, P, ldp, off, acc, u, ldu);
  store(sq, acc);
}

// whiten_block on the last n < kBlock points, through a zero-padded copy.
ILOGMR_INLINE void whiten_tail(const double* z, Index ldz, Index n, int rows, const double* P, Index ldp,
                               const double* off, double* sq, double* u, Index ldu) {
  double zp[kMaxRows * kBlock] = {}, up[kMaxRows * kBlock], sp[kBlock];
  for (int t = 0; t < rows; ++t)
    for (Index j = 0; j < n; ++j) zp[t * kBlock + j] = z[t * ldz + j];
  whiten_block(zp, kBlock, rows, P, ldp, off, sp, u == nullptr ? nullptr : up, kBlock);
  for (Index j = 0; j < n; ++j) sq[j] = sp[j];
  if (u != nullptr)
    for (int t = 0; t < rows; ++t)
      for (Index j = 0; j < n; ++j) u[t * ldu + j] = up[t * kBlock + j];
}

ILOGMR_INLINE double dot_impl(const double* a, const double* b, Index n) {
  V4 s0 = {}, s1 = {}, a0, a1, b0, b1;
  Index j = 0;
  for (; j + kBlock <= n; j += kBlock) {
    std::memcpy(&a0, a + j, sizeof a0);
    std::memcpy(&a1, a + j + 4, sizeof a1);
    std::memcpy(&b0, b + j, sizeof b0);
    std::memcpy(&b1, b + j + 4, sizeof b1);
    s0 += a0 * b0;
    s1 += a1 * b1;
  }
  const V4 s = s0 + s1;  // lanes l and l + 4
  double r = (s[0] + s[2]) + (s[1] + s[3]);
  for (; j < n; ++j) r += a[j] * b[j];
  return r;
}

typedef long long V4l __attribute__((vector_size(4 * sizeof(long long))));

// exp(x) for x in [-708, 709], the operations of Eigen 3.4's pexp_double (Cephes: x = g + n log 2,
// a rational approximation of exp(g), times 2^n) one by one: the values Eigen's array exp() gave
// EM on SSE2 without FMA for its vectorised elements (Eigen took std::exp for an array's unaligned
// head and its tail; ~1 ulp apart). floor by the 1.5 2^52 rounding trick (exact for |v| < 2^51),
// 2^n built from the bits of n + 1023 (exact for n >= -1022).
ILOGMR_INLINE void exp4(V4& x) {            // in place (a V4 argument or result by value would change the ABI)
  const double round = 6755399441055744.0;  // 1.5 2^52
  const V4 v = 1.4426950408889634073599 * x + 0.5;
  const V4 r = (v + round) - round;  // v rounded to nearest
  V4l gt = r > v, one_bits;
  const V4 one = {1.0, 1.0, 1.0, 1.0};
  std::memcpy(&one_bits, &one, sizeof one);
  gt &= one_bits;
  V4 corr;
  std::memcpy(&corr, &gt, sizeof gt);
  const V4 fx = r - corr;  // floor(v)
  x = x - fx * 0.693145751953125;
  x = x - fx * 1.42860682030941723212e-6;
  const V4 x2 = x * x;
  V4 px = 1.26177193074810590878e-4 * x2 + 3.02994407707441961300e-2;
  px = px * x2 + 9.99999999999999999910e-1;
  px = px * x;
  V4 qx = 3.00198505138664455042e-6 * x2 + 2.52448340349684104192e-3;
  qx = qx * x2 + 2.27265548208155028766e-1;
  qx = qx * x2 + 2.00000000000000000009e0;
  x = px / (qx - px);
  x = 2.0 * x + 1.0;
  const V4 k = fx + (4503599627370496.0 + 1023.0);  // 2^52 + n + 1023: n + 1023 in the low mantissa bits
  V4l bits;
  std::memcpy(&bits, &k, sizeof k);
  bits <<= 52;
  V4 scale;
  std::memcpy(&scale, &bits, sizeof bits);
  x = x * scale;
}

// atan2(y, x) for y, x >= 0, not both 0, in place in y: the argument reduction and the rational
// approximation of the Cephes library's atan (t = y / x; t > tan(3 pi / 8): pi/2 + atan(-1 / t);
// t > 0.66: pi/4 + atan((t - 1) / (t + 1)); else atan(t), each with its low-order correction),
// formed from y and x without the quotient t. Within ~2 ulp of std::atan2 (kernels_test).
ILOGMR_INLINE void atan2_nonneg4(V4& y, const V4& x) {
  const V4 zero = {0.0, 0.0, 0.0, 0.0};
  const auto big = y > 2.41421356237309504880 * x;
  const auto mid = y > 0.66 * x;
  const V4 num = big ? -x : (mid ? y - x : y);
  const V4 den = big ? y : (mid ? y + x : x);
  const V4 base = big ? zero + 1.57079632679489661923 : (mid ? zero + 0.785398163397448309616 : zero);
  const V4 low = big ? zero + 6.123233995736765886130e-17 : (mid ? zero + 3.061616997868382943065e-17 : zero);
  const V4 t = num / den;
  const V4 z = t * t;
  V4 p = -8.750608600031904122785e-1 * z - 1.615753718733365076637e1;
  p = p * z - 7.500855792314704667340e1;
  p = p * z - 1.228866684490136173410e2;
  p = p * z - 6.485021904942025371773e1;
  V4 q = z + 2.485846490142306297962e1;
  q = q * z + 1.650270098316988542046e2;
  q = q * z + 4.328810604912902668951e2;
  q = q * z + 4.853903996359136964868e2;
  q = q * z + 1.945506571482613964425e2;
  const V4 r = t * (z * p / q) + t;
  y = base + (r + low);
}

// out = exp(max(a - m, -700)) and sum += out for 4 values.
ILOGMR_INLINE void exp_shifted4(const double* a, const double* m, double* out, double* sum) {
  V4 va, vm, vs;
  std::memcpy(&va, a, sizeof va);
  std::memcpy(&vm, m, sizeof vm);
  std::memcpy(&vs, sum, sizeof vs);
  V4 x = va - vm;
  const V4 lo = {-700.0, -700.0, -700.0, -700.0};
  x = x < lo ? lo : x;
  exp4(x);
  vs += x;
  std::memcpy(out, &x, sizeof x);
  std::memcpy(sum, &vs, sizeof vs);
}

}  // namespace

namespace {

// whiten_block over the whole blocks of n points; the points done are returned.
template <class Rows>
ILOGMR_INLINE Index whiten_blocks(const double* z, Index ldz, Index n, Rows rows, const double* P, Index ldp,
                                  const double* off, double* sq, double* u, Index ldu) {
  Index j = 0;
  for (; j + kBlock <= n; j += kBlock)
    whiten_block(z + j, ldz, rows, P, ldp, off, sq + j, u == nullptr ? nullptr : u + j, ldu);
  return j;
}

// whiten_blocks with the row count a compile-time constant when it is one of Rs (inlined into each
// clone: a lambda or a non-inlined helper would be compiled for the baseline only).
template <int... Rs>
ILOGMR_INLINE Index whiten_blocks_fixed(std::integer_sequence<int, Rs...>, const double* z, Index ldz, Index n,
                                        int rows, const double* P, Index ldp, const double* off, double* sq, double* u,
                                        Index ldu) {
  Index j = -1;
  const bool fixed =
      ((rows == Rs &&
        (j = whiten_blocks(z, ldz, n, std::integral_constant<int, Rs>{}, P, ldp, off, sq, u, ldu), true)) ||
       ...);
  return fixed ? j : whiten_blocks(z, ldz, n, rows, P, ldp, off, sq, u, ldu);
}

}  // namespace

ILOGMR_CLONES_FMA void whiten_rows(const double* z, Index ldz, Index n, int rows, const double* P, Index ldp,
                                   const double* off, double* sq, double* u, Index ldu) {
  const Index j = whiten_blocks_fixed(FixedDims{}, z, ldz, n, rows, P, ldp, off, sq, u, ldu);
  if (j < n) whiten_tail(z + j, ldz, n - j, rows, P, ldp, off, sq + j, u == nullptr ? nullptr : u + j, ldu);
}

ILOGMR_CLONES_FMA double dot(const double* a, const double* b, Index n) { return dot_impl(a, b, n); }

namespace {

// The four dot products of rows a0, a1 with rows b0, b1 over n values, each summed as dot_impl
// sums (kBlock partial sums added pairwise, then the remainder): each row block loaded once.
ILOGMR_INLINE void dot2x2(const double* a0, const double* a1, const double* b0, const double* b1, Index n, double* r) {
  V8 s00{}, s01{}, s10{}, s11{}, x0, x1, y0, y1;
  Index j = 0;
  for (; j + kBlock <= n; j += kBlock) {
    load(x0, a0 + j);
    load(x1, a1 + j);
    load(y0, b0 + j);
    load(y1, b1 + j);
    s00.lo += x0.lo * y0.lo;
    s00.hi += x0.hi * y0.hi;
    s01.lo += x0.lo * y1.lo;
    s01.hi += x0.hi * y1.hi;
    s10.lo += x1.lo * y0.lo;
    s10.hi += x1.hi * y0.hi;
    s11.lo += x1.lo * y1.lo;
    s11.hi += x1.hi * y1.hi;
  }
  const V8* s[4] = {&s00, &s01, &s10, &s11};
  const double* a[4] = {a0, a0, a1, a1};
  const double* b[4] = {b0, b1, b0, b1};
  for (int q = 0; q < 4; ++q) {
    const V4 t = s[q]->lo + s[q]->hi;  // lanes l and l + 4
    double v = (t[0] + t[2]) + (t[1] + t[3]);
    for (Index k = j; k < n; ++k) v += a[q][k] * b[q][k];
    r[q] = v;
  }
}

}  // namespace

ILOGMR_CLONES_FMA void lower_gram(const double* c, Index ldc, int d, Index n, double scale, double* out, Index ldo) {
  // 2 x 2 tiles of the lower triangle (a diagonal tile's upper entry is computed, not written);
  // the last row and column alone when d is odd.
  int j = 0;
  for (; j + 1 < d; j += 2) {
    for (int i = j; i + 1 < d; i += 2) {
      double r[4];
      dot2x2(c + i * ldc, c + (i + 1) * ldc, c + j * ldc, c + (j + 1) * ldc, n, r);
      out[i + j * ldo] = scale * r[0];
      if (i > j) out[i + (j + 1) * ldo] = scale * r[1];
      out[i + 1 + j * ldo] = scale * r[2];
      out[i + 1 + (j + 1) * ldo] = scale * r[3];
    }
    if (d % 2 == 1) {
      out[d - 1 + j * ldo] = scale * dot_impl(c + (d - 1) * ldc, c + j * ldc, n);
      out[d - 1 + (j + 1) * ldo] = scale * dot_impl(c + (d - 1) * ldc, c + (j + 1) * ldc, n);
    }
  }
  if (j < d) out[j + j * ldo] = scale * dot_impl(c + j * ldc, c + j * ldc, n);
}

ILOGMR_CLONES void center_scale(const double* z, Index ld, int d, Index n, const double* mean, const double* s,
                                double* c) {
  for (int t = 0; t < d; ++t) {
    const double m = mean[t];
    const double* zt = z + t * ld;
    double* ct = c + t * ld;
    for (Index j = 0; j < n; ++j) ct[j] = (zt[j] - m) * s[j];
  }
}

ILOGMR_CLONES void sq_distances(const double* z, Index ld, int d, Index n, const double* c, double* out, bool min) {
  for (Index j0 = 0; j0 < n; j0 += 64) {  // 64 points at a time: the partial sums stay in L1
    const Index len = std::min<Index>(64, n - j0);
    double acc[64];
    for (Index j = 0; j < len; ++j) acc[j] = 0.0;
    for (int t = 0; t < d; ++t) {
      const double* zt = z + t * ld + j0;
      const double ct = c[t];
      for (Index j = 0; j < len; ++j) acc[j] += (zt[j] - ct) * (zt[j] - ct);
    }
    double* o = out + j0;
    if (min)
      for (Index j = 0; j < len; ++j) o[j] = std::min(o[j], acc[j]);
    else
      for (Index j = 0; j < len; ++j) o[j] = acc[j];
  }
}

namespace {

ILOGMR_INLINE void dist_term(V4& s, const double* b, double q, double w) {  // s += (w t) t, t = q - b
  V4 x;
  std::memcpy(&x, b, sizeof x);
  const V4 t = q - x;
  s += (w * t) * t;
}

// One block of block_sq_distances.
ILOGMR_INLINE void block_sq_distance(const double* b, int k, const double* q, const double* w, double bound,
                                     double* out, V4& part) {
  V4 s0 = {0, 0, 0, 0}, s1 = s0, s2 = s0, s3 = s0;
  int d = 0;
  for (; d + 4 <= k; d += 4) {
    dist_term(s0, b + 4 * d, q[d], w[d]);
    dist_term(s1, b + 4 * (d + 1), q[d + 1], w[d + 1]);
    dist_term(s2, b + 4 * (d + 2), q[d + 2], w[d + 2]);
    dist_term(s3, b + 4 * (d + 3), q[d + 3], w[d + 3]);
    part = (s0 + s1) + (s2 + s3);
    if (part[0] >= bound && part[1] >= bound && part[2] >= bound && part[3] >= bound) {
      std::memcpy(out, &part, sizeof part);
      return;
    }
  }
  if (d < k) dist_term(s0, b + 4 * d, q[d], w[d]);
  if (d + 1 < k) dist_term(s1, b + 4 * (d + 1), q[d + 1], w[d + 1]);
  if (d + 2 < k) dist_term(s2, b + 4 * (d + 2), q[d + 2], w[d + 2]);
  part = (s0 + s1) + (s2 + s3);
  std::memcpy(out, &part, sizeof part);
}

}  // namespace

ILOGMR_CLONES double block_sq_distances(const double* blocks, Index nb, int k, const double* q, const double* w,
                                        double bound, double* out) {
  const double inf = std::numeric_limits<double>::infinity();
  V4 lo = {inf, inf, inf, inf};
  for (Index b = 0; b < nb; ++b) {
    V4 p;
    block_sq_distance(blocks + 4 * k * b, k, q, w, bound, out + 4 * b, p);
    lo = p < lo ? p : lo;
  }
  return std::min(std::min(lo[0], lo[1]), std::min(lo[2], lo[3]));
}

ILOGMR_CLONES void standardize_rows(double* z, Index ld, int d, Index n, const double* mean, const double* scale) {
  for (int t = 0; t < d; ++t) {
    double* zt = z + t * ld;
    const double m = mean[t], s = scale[t];
    for (Index j = 0; j < n; ++j) zt[j] = (zt[j] - m) / s;
  }
}

ILOGMR_CLONES_FMA void log_density(double base, const double* sq, Index n, double* out) {
  for (Index j = 0; j < n; ++j) out[j] = base - 0.5 * sq[j];
}

ILOGMR_CLONES_FMA void affine_rows(const double* u, Index ldu, int dx, Index n, const double* a, Index lda,
                                   const double* b, int dy, double* p, Index ldp) {
  for (int i = 0; i < dy; ++i) {
    double* pi = p + i * ldp;
    const double a0 = a[i];
    for (Index j = 0; j < n; ++j) pi[j] = 0.0 + a0 * u[j];  // fused with 0 (as set_mul)
    for (int t = 1; t < dx; ++t) {
      const double at = a[i + t * lda];
      const double* ut = u + t * ldu;
      for (Index j = 0; j < n; ++j) pi[j] += at * ut[j];
    }
    const double bi = b[i];
    for (Index j = 0; j < n; ++j) pi[j] += bi;
  }
}

ILOGMR_CLONES_FMA void divide_accumulate(double* h, const double* s, Index n, const double* p, Index ldp, int dy,
                                         double* acc, Index ldacc) {
  for (Index j = 0; j < n; ++j) h[j] /= s[j];
  for (int i = 0; i < dy; ++i) {
    const double* pi = p + i * ldp;
    double* ai = acc + i * ldacc;
    for (Index j = 0; j < n; ++j) ai[j] += pi[j] * h[j];
  }
}

ILOGMR_CLONES_FMA void exp_shifted(const double* a, const double* m, Index n, double* out, double* sum) {
  Index j = 0;
  for (; j + 4 <= n; j += 4) exp_shifted4(a + j, m + j, out + j, sum + j);
  if (j == n) return;
  double pa[4] = {}, pm[4] = {}, po[4], ps[4] = {};
  for (Index i = 0; j + i < n; ++i) {
    pa[i] = a[j + i];
    pm[i] = m[j + i];
    ps[i] = sum[j + i];
  }
  exp_shifted4(pa, pm, po, ps);
  for (Index i = 0; j + i < n; ++i) {
    out[j + i] = po[i];
    sum[j + i] = ps[i];
  }
}

ILOGMR_CLONES_FMA void atan2_nonneg(const double* y, const double* x, Index n, double* out) {
  Index j = 0;
  V4 vy, vx;
  for (; j + 4 <= n; j += 4) {
    std::memcpy(&vy, y + j, sizeof vy);
    std::memcpy(&vx, x + j, sizeof vx);
    atan2_nonneg4(vy, vx);
    std::memcpy(out + j, &vy, sizeof vy);
  }
  if (j == n) return;
  double py[4] = {0.0, 0.0, 0.0, 0.0}, px[4] = {1.0, 1.0, 1.0, 1.0};
  for (Index i = 0; j + i < n; ++i) {
    py[i] = y[j + i];
    px[i] = x[j + i];
  }
  std::memcpy(&vy, py, sizeof vy);
  std::memcpy(&vx, px, sizeof vx);
  atan2_nonneg4(vy, vx);
  std::memcpy(py, &vy, sizeof vy);
  for (Index i = 0; j + i < n; ++i) out[j + i] = py[i];
}

ILOGMR_CLONES_FMA double multiply_add(double a, double b, double c) { return a * b + c; }

bool fused() {
  const double e = std::ldexp(1.0, -30);  // (1 + e)(1 - e) = 1 - e^2: rounds to 1 unless fused
  return multiply_add(1.0 + e, 1.0 - e, -1.0) != 0.0;
}

}  // namespace ilogmr::kernels
