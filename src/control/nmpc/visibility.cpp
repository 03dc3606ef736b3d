#include "control/nmpc/visibility.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

namespace ibvs::nmpc {
namespace {

// ---- Forward-mode jets in the kNz variables z ------------------------------------------------
// Jet<1>: value and gradient. Jet<2>: + Hessian, stored as its upper triangle (symmetric), packed
// row by row: entry p holds ∂²/∂z_{kPack.i[p]}∂z_{kPack.j[p]}, kPack.i[p] ≤ kPack.j[p].

constexpr int kNh = kNz * (kNz + 1) / 2;

struct PackedIndex {
  int i[kNh];
  int j[kNh];
};
constexpr PackedIndex MakePackedIndex() {
  PackedIndex idx{};
  int p = 0;
  for (int i = 0; i < kNz; ++i) {
    for (int j = i; j < kNz; ++j, ++p) {
      idx.i[p] = i;
      idx.j[p] = j;
    }
  }
  return idx;
}
constexpr PackedIndex kPack = MakePackedIndex();

struct NoHessian {};
using Grad = Eigen::Matrix<double, kNz, 1>;
using PackedHess = Eigen::Matrix<double, kNh, 1>;

template <int kOrder>
struct Jet {
  static_assert(kOrder == 1 || kOrder == 2, "Jet order is 1 or 2");
  double v = 0.0;
  Grad g = Grad::Zero();
  std::conditional_t<kOrder == 2, PackedHess, NoHessian> h{};

  /// The independent variable z_i with value value.
  static Jet Variable(double value, int i) {
    Jet r;
    r.v = value;
    r.g[i] = 1.0;
    if constexpr (kOrder == 2) r.h.setZero();
    return r;
  }
};

// a b: H = b Ha + a Hb + ga gbᵀ + gb gaᵀ.
template <int O>
Jet<O> operator*(const Jet<O>& a, const Jet<O>& b) {
  Jet<O> r;
  r.v = a.v * b.v;
  r.g = b.v * a.g + a.v * b.g;
  if constexpr (O == 2) {
    r.h = b.v * a.h + a.v * b.h;
    for (int i = 0, p = 0; i < kNz; ++i) {
      const double ai = a.g[i], bi = b.g[i];
      for (int j = i; j < kNz; ++j, ++p) r.h[p] += ai * b.g[j] + bi * a.g[j];
    }
  }
  return r;
}

template <int O>
Jet<O> operator+(const Jet<O>& a, const Jet<O>& b) {
  Jet<O> r;
  r.v = a.v + b.v;
  r.g = a.g + b.g;
  if constexpr (O == 2) r.h = a.h + b.h;
  return r;
}

template <int O>
Jet<O> operator-(const Jet<O>& a, const Jet<O>& b) {
  Jet<O> r;
  r.v = a.v - b.v;
  r.g = a.g - b.g;
  if constexpr (O == 2) r.h = a.h - b.h;
  return r;
}

template <int O>
Jet<O> operator-(const Jet<O>& a) {
  Jet<O> r;
  r.v = -a.v;
  r.g = -a.g;
  if constexpr (O == 2) r.h = -a.h;
  return r;
}

template <int O>
Jet<O> operator*(double c, const Jet<O>& a) {
  Jet<O> r;
  r.v = c * a.v;
  r.g = c * a.g;
  if constexpr (O == 2) r.h = c * a.h;
  return r;
}

template <int O>
Jet<O> operator+(const Jet<O>& a, double c) {
  Jet<O> r = a;
  r.v += c;
  return r;
}

template <int O>
Jet<O> operator-(double c, const Jet<O>& a) {
  Jet<O> r = -a;
  r.v += c;
  return r;
}

// Scalar function φ of a jet, given φ(a), φ'(a), φ''(a): H = φ' Ha + φ'' ga gaᵀ.
template <int O>
Jet<O> Chain(const Jet<O>& a, double f0, double f1, double f2) {
  Jet<O> r;
  r.v = f0;
  r.g = f1 * a.g;
  if constexpr (O == 2) {
    r.h = f1 * a.h;
    for (int i = 0, p = 0; i < kNz; ++i) {
      const double f2ai = f2 * a.g[i];
      for (int j = i; j < kNz; ++j, ++p) r.h[p] += f2ai * a.g[j];
    }
  }
  return r;
}

// The same functions on double (order 0) and on jets.
double Value(double a) { return a; }
template <int O>
double Value(const Jet<O>& a) {
  return a.v;
}

double Inv(double a) { return 1.0 / a; }
template <int O>
Jet<O> Inv(const Jet<O>& a) {
  const double f0 = 1.0 / a.v;
  return Chain(a, f0, -f0 * f0, 2.0 * f0 * f0 * f0);
}

double InvSqrt(double a) { return 1.0 / std::sqrt(a); }
template <int O>
Jet<O> InvSqrt(const Jet<O>& a) {  // a^(−1/2)
  const double f0 = 1.0 / std::sqrt(a.v);
  const double inv_a = 1.0 / a.v;
  return Chain(a, f0, -0.5 * f0 * inv_a, 0.75 * f0 * inv_a * inv_a);
}

double Cos(double a) { return std::cos(a); }
double Sin(double a) { return std::sin(a); }
template <int O>
Jet<O> Cos(const Jet<O>& a) {
  const double c = std::cos(a.v), s = std::sin(a.v);
  return Chain(a, c, -s, -c);
}
template <int O>
Jet<O> Sin(const Jet<O>& a) {
  const double c = std::cos(a.v), s = std::sin(a.v);
  return Chain(a, s, c, -s);
}

// ---- The projection, once, on any scalar type -------------------------------------------------

/// Pixels (col, row of each point) and depths p_z^C of the four points for z (header comment).
template <typename T>
void ProjectTargetPoints(const std::array<T, kNz>& z, const VisibilityGeometry& geo,
                         const TiltExtrapolation* tilt, std::array<T, kNumVisibilityRows>* px,
                         std::array<double, kNumTargetPoints>* depth_m) {
  const T& s1 = z[kZs1];
  const T& s2 = z[kZs2];
  const T& s3 = z[kZs3];
  const T& s4 = z[kZs4];
  // The commanded force, or its extrapolation beyond the measured tilt (TiltExtrapolation).
  const double o = tilt != nullptr ? tilt->overshoot : 0.0;
  auto force = [&](int zi, int axis) {
    return o == 0.0 ? z[zi] : (1.0 + o) * z[zi] + (-o * tilt->f_measured[axis]);
  };
  const T f1 = force(kZf1, 0);
  const T f2 = force(kZf2, 1);
  const T f3 = force(kZf3, 2);

  // (3.23) tilt of C (= B) without trig: h = g − f3 = (T/m) cθ cφ, ρ = √(f1² + h²),
  // n = ‖(f1, f2, f3 − g)‖ = T/m; cφ = ρ/n, sφ = f2/n, cθ = h/ρ, sθ = −f1/ρ.
  const T h = geo.g - f3;
  const T rho2 = f1 * f1 + h * h;
  const T inv_rho = InvSqrt(rho2);
  const T inv_n = InvSqrt(rho2 + f2 * f2);
  const T c_th = h * inv_rho;
  const T s_th = -(f1 * inv_rho);
  const T c_ph = (rho2 * inv_rho) * inv_n;
  const T s_ph = f2 * inv_n;
  // Entries of R_VCᵀ, R_VC = Ry(θ) Rx(φ) (2.3) (row 1 is (cθ, 0, −sθ)).
  const T r21 = s_th * s_ph, r22 = c_ph, r23 = c_th * s_ph;
  const T r31 = -(f1 * inv_n), r32 = -s_ph, r33 = h * inv_n;  // R_VC E3 = (−f1, −f2, h)/n

  // P_k^V = Z*(s1, s2, s3) + ox e + oy e⊥ with e = (cos α, sin α, 0), e⊥ = (−sin α, cos α, 0),
  // α = s4 − β (columns of Rz(α)), (ox, oy) = o_k. In C: P_k^C = A + ox U + oy W − d^C with
  // A = R_VCᵀ Z*(s1, s2, s3), U = R_VCᵀ e, W = R_VCᵀ e⊥ (shared by the four points).
  const T zs1 = geo.z_star_m * s1, zs2 = geo.z_star_m * s2, zs3 = geo.z_star_m * s3;
  const T ca = Cos(s4 + (-geo.beta_rad)), sa = Sin(s4 + (-geo.beta_rad));
  const T A1 = c_th * zs1 - s_th * zs3;
  const T A2 = r21 * zs1 + r22 * zs2 + r23 * zs3;
  const T A3 = r31 * zs1 + r32 * zs2 + r33 * zs3;
  const T U1 = c_th * ca;
  const T U2 = r21 * ca + r22 * sa;
  const T U3 = r31 * ca + r32 * sa;
  const T W1 = -(c_th * sa);
  const T W2 = r22 * ca - r21 * sa;
  const T W3 = r32 * ca - r31 * sa;

  for (int k = 0; k < kNumTargetPoints; ++k) {
    const double ox = geo.offsets_m[k].x(), oy = geo.offsets_m[k].y();
    const T p1 = A1 + ox * U1 + oy * W1 + (-geo.d_C_m.x());
    const T p2 = A2 + ox * U2 + oy * W2 + (-geo.d_C_m.y());
    const T p3 = A3 + ox * U3 + oy * W3 + (-geo.d_C_m.z());
    // (2.16) and the pixel conversion of camera_model.hpp (no distortion).
    const T inv_p3 = Inv(p3);
    (*px)[2 * k] = (geo.fx_px * p1) * inv_p3 + geo.cx_px;
    (*px)[2 * k + 1] = (geo.fy_px * p2) * inv_p3 + geo.cy_px;
    if (depth_m != nullptr) (*depth_m)[k] = Value(p3);
  }
}

std::array<double, kNz> ZFrom(const State& x, const Input& u) {
  std::array<double, kNz> z{};
  for (int i = 0; i < kNz; ++i) z[i] = i < kNzState ? x[ZStateIndex(i)] : u[ZInputIndex(i)];
  return z;
}

template <int O>
void PredictWithJets(const std::array<double, kNz>& z0, const VisibilityGeometry& geo,
                     const TiltExtrapolation* tilt, std::array<PixelJet, kNumVisibilityRows>* out,
                     std::array<double, kNumTargetPoints>* depth_m) {
  std::array<Jet<O>, kNz> z;
  for (int i = 0; i < kNz; ++i) z[i] = Jet<O>::Variable(z0[i], i);
  std::array<Jet<O>, kNumVisibilityRows> px;
  ProjectTargetPoints(z, geo, tilt, &px, depth_m);
  for (int r = 0; r < kNumVisibilityRows; ++r) {
    PixelJet& o = (*out)[r];
    o.value = px[r].v;
    o.grad = px[r].g;
    if constexpr (O == 2) {
      for (int p = 0; p < kNh; ++p) {
        o.hess(kPack.i[p], kPack.j[p]) = px[r].h[p];
        o.hess(kPack.j[p], kPack.i[p]) = px[r].h[p];
      }
    } else {
      o.hess.setZero();
    }
  }
}

}  // namespace

Eigen::Vector3d TiltExtrapolation::ForceOfTilt(double roll_rad, double pitch_rad, double g) {
  const double cf = std::cos(roll_rad), sf = std::sin(roll_rad);
  const double ct = std::cos(pitch_rad), st = std::sin(pitch_rad);
  return g * Eigen::Vector3d(-cf * st, sf, 1.0 - cf * ct);
}

VisibilityGeometry VisibilityGeometry::From(const CameraIntrinsics& intrinsics,
                                            const std::array<Vec3, kNumTargetPoints>& target_N,
                                            double beta_rad, double z_star_m, double g,
                                            const Vec3& d_C_m) {
  VisibilityGeometry geo;
  geo.z_star_m = z_star_m;
  geo.g = g;
  Vec2 centroid = Vec2::Zero();
  for (const Vec3& p : target_N) centroid += p.head<2>() / kNumTargetPoints;
  for (int k = 0; k < kNumTargetPoints; ++k) geo.offsets_m[k] = target_N[k].head<2>() - centroid;
  geo.beta_rad = beta_rad;
  geo.fx_px = intrinsics.fx_px();
  geo.fy_px = intrinsics.fy_px();
  geo.cx_px = intrinsics.cx_px();
  geo.cy_px = intrinsics.cy_px();
  geo.d_C_m = d_C_m;
  return geo;
}

void PredictImagePoints(const State& x, const Input& u, const VisibilityGeometry& geo, int order,
                        std::array<PixelJet, kNumVisibilityRows>* out,
                        std::array<double, kNumTargetPoints>* depth_m,
                        const TiltExtrapolation* tilt) {
  if (out == nullptr) throw std::invalid_argument("PredictImagePoints: out is null");
  const std::array<double, kNz> z = ZFrom(x, u);
  switch (order) {
    case 0: {
      std::array<double, kNumVisibilityRows> px{};
      ProjectTargetPoints(z, geo, tilt, &px, depth_m);
      for (int r = 0; r < kNumVisibilityRows; ++r) {
        (*out)[r].value = px[r];
        (*out)[r].grad.setZero();
        (*out)[r].hess.setZero();
      }
      return;
    }
    case 1:
      PredictWithJets<1>(z, geo, tilt, out, depth_m);
      return;
    case 2:
      PredictWithJets<2>(z, geo, tilt, out, depth_m);
      return;
    default:
      throw std::invalid_argument("PredictImagePoints: order must be 0, 1 or 2");
  }
}

PixelJet SoftMinBorderDistance(const std::array<PixelJet, kNumVisibilityRows>& points, int width_px,
                               int height_px, double softness_px, int order) {
  if (!(softness_px > 0.0)) throw std::invalid_argument("SoftMinBorderDistance: softness <= 0");
  // The 16 distances: from the near border (+jet) and the far one (size − 1 − jet)
  constexpr int kD = 2 * kNumVisibilityRows;
  std::array<double, kD> d{};
  for (int q = 0; q < kNumVisibilityRows; ++q) {
    const int size = q % 2 == 0 ? width_px : height_px;
    d[2 * q] = points[q].value;
    d[2 * q + 1] = size - 1 - points[q].value;
  }
  const double d_min = *std::min_element(d.begin(), d.end());
  // Shifted by the minimum: every exponent ≤ 0, the largest exactly 0 (no overflow)
  std::array<double, kD> w{};
  double sum = 0.0;
  for (int i = 0; i < kD; ++i) sum += (w[i] = std::exp(-(d[i] - d_min) / softness_px));
  for (double& wi : w) wi /= sum;
  PixelJet out;
  out.value = d_min - softness_px * std::log(sum);
  out.grad.setZero();
  out.hess.setZero();
  if (order < 1) return out;
  for (int q = 0; q < kNumVisibilityRows; ++q) {
    out.grad += (w[2 * q] - w[2 * q + 1]) * points[q].grad;
  }
  if (order < 2) return out;
  for (int q = 0; q < kNumVisibilityRows; ++q) {
    const double wn = w[2 * q], wf = w[2 * q + 1];
    out.hess += (wn - wf) * points[q].hess;
    // Σ w_i ∇d_i ∇d_iᵀ: ∇d = ±grad, so both distances of a jet give (wn + wf) g gᵀ
    out.hess -= ((wn + wf) / softness_px) * (points[q].grad * points[q].grad.transpose());
  }
  out.hess += (1.0 / softness_px) * (out.grad * out.grad.transpose());
  return out;
}

}  // namespace ibvs::nmpc
