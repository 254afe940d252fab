#include "vcpflight/analysis.hpp"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "vcpflight/riccati.hpp"
#include "vcpflight/so3.hpp"
#include "vcpflight/validation.hpp"

namespace vcpflight {

namespace {
// Y = (b_w / m) B_c^T - K
Mat36 lemma2_Y(const VehicleParams& p, const Mat36& K, double b_w) {
  Mat36 Y = -K;
  Y.rightCols<3>().diagonal().array() += b_w / p.m;
  return Y;
}
void check_common(const VehicleParams& p, double alpha, double b_w) {
  p.validate();
  require_positive(alpha, "alpha");
  require_positive(b_w, "b_w");
}
}  // namespace

Mat9 lyapunov_P_v(const Mat6& P, double k_p) {
  require_finite(P, "P");
  require_positive(k_p, "k_p");
  Mat9 Pv = Mat9::Zero();
  Pv.topLeftCorner<3, 3>() = 0.5 * Mat3::Identity();
  Pv.bottomRightCorner<6, 6>() = k_p * P;
  return Pv;
}

Mat9 lyapunov_P_f(const VehicleParams& p, double alpha, const Mat36& K, const Mat6& Q_c, double k_p, double b_w) {
  check_common(p, alpha, b_w);
  require_positive(k_p, "k_p");
  require_finite(K, "K");
  require_finite(Q_c, "Q_c");
  const double gamma = 1.0 + alpha;
  const Mat36 off = lemma2_Y(p, K, b_w) / (2.0 * p.l * gamma);
  Mat9 Pf;
  Pf.topLeftCorner<3, 3>() = (b_w * alpha / (p.m * gamma)) * Mat3::Identity();
  Pf.topRightCorner<3, 6>() = off;
  Pf.bottomLeftCorner<6, 3>() = off.transpose();
  Pf.bottomRightCorner<6, 6>() = k_p * Q_c;
  return Pf;
}

Mat6 lemma2_S(const VehicleParams& p, double alpha, const Mat36& K, double b_w) {
  check_common(p, alpha, b_w);
  require_finite(K, "K");
  const double gamma = 1.0 + alpha;
  const Mat36 Y = lemma2_Y(p, K, b_w);
  return (p.m / (4.0 * b_w * p.l * p.l * gamma * alpha)) * (Y.transpose() * Y);
}

namespace {
double lemma2_bound_unchecked(const VehicleParams& p, double alpha, const Mat36& K, double lmin_Q, double b_w) {
  const double gamma = 1.0 + alpha;
  const Mat36 Y = lemma2_Y(p, K, b_w);
  // lambda_M(Y^T Y) = lambda_M(Y Y^T), a 3 x 3 problem.
  const Mat3 YYt = Y * Y.transpose();
  const double lmax = Eigen::SelfAdjointEigenSolver<Mat3>(YYt, Eigen::EigenvaluesOnly).eigenvalues()(2);
  return (p.m / (4.0 * b_w * p.l * p.l * gamma * alpha)) * lmax / lmin_Q;
}
double min_eigenvalue_spd(const Mat6& Q_c) {
  require_spd(Q_c, "Q_c");
  return Eigen::SelfAdjointEigenSolver<Mat6>(Q_c, Eigen::EigenvaluesOnly).eigenvalues()(0);
}
}  // namespace

double lemma2_bound(const VehicleParams& p, double alpha, const Mat36& K, const Mat6& Q_c, double b_w) {
  check_common(p, alpha, b_w);
  require_finite(K, "K");
  return lemma2_bound_unchecked(p, alpha, K, min_eigenvalue_spd(Q_c), b_w);
}

double lemma2_bound_max(const VehicleParams& p, double alpha, const Mat36& K, const Mat6& Q_c, double b_lower,
                        double b_upper, int n_grid) {
  check_common(p, alpha, b_lower);
  require_positive(b_upper, "b_upper");
  if (!(b_lower < b_upper))
    throw_invalid("b_lower must be < b_upper, got b_lower = " + format_double(b_lower) +
                  " and b_upper = " + format_double(b_upper));
  if (n_grid < 2) throw_invalid("n_grid must be >= 2, got " + std::to_string(n_grid));
  require_finite(K, "K");
  const double lmin_Q = min_eigenvalue_spd(Q_c);
  double best = 0.0;
  for (int i = 0; i < n_grid; ++i) {
    const double b = i + 1 == n_grid ? b_upper : b_lower + (b_upper - b_lower) * i / (n_grid - 1);
    best = std::max(best, lemma2_bound_unchecked(p, alpha, K, lmin_Q, b));
  }
  return best;
}

double lemma2_exact_threshold(const VehicleParams& p, double alpha, const Mat36& K, const Mat6& Q_c, double b_w) {
  require_spd(Q_c, "Q_c");
  const Mat6 S = lemma2_S(p, alpha, K, b_w);
  // Q^{-1/2} S Q^{-1/2} through the eigendecomposition of Q
  Eigen::SelfAdjointEigenSolver<Mat6> eq(Q_c);
  const Mat6 Qmh = eq.eigenvectors() * eq.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() *
                   eq.eigenvectors().transpose();
  const Mat6 T = Qmh * S * Qmh;
  return Eigen::SelfAdjointEigenSolver<Mat6>(0.5 * (T + T.transpose()), Eigen::EigenvaluesOnly).eigenvalues()(5);
}

Vec9 lyapunov_nu(const VcpController& c, const State& x, const Reference& ref) {
  x.validate("x");
  ref.validate("ref");
  Vec9 nu;
  nu.head<3>() = x.R * Vec3(-x.omega.y(), x.omega.x(), 0.0);  // R (e3 x omega)
  nu.tail<6>() = c.xi(x, ref);
  return nu;
}

double lyapunov_V(const VcpController& c, const State& x, const Reference& ref) {
  const Vec9 nu = lyapunov_nu(c, x, ref);
  const VehicleParams& p = c.params();
  const double gamma = c.transform().gamma();
  return 0.5 * nu.head<3>().squaredNorm() + c.k_p() * nu.tail<6>().dot(c.P() * nu.tail<6>()) +
         p.g / (p.l * gamma) * (1.0 - x.R(2, 2));
}

double lyapunov_V_dot(const VcpController& c, const State& x, const StateDerivative& xdot, const Reference& ref) {
  x.validate("x");
  ref.validate("ref");
  require_finite(xdot.r_dot, "xdot.r_dot");
  require_finite(xdot.R_dot, "xdot.R_dot");
  require_finite(xdot.v_dot, "xdot.v_dot");
  require_finite(xdot.omega_dot, "xdot.omega_dot");
  const VehicleParams& p = c.params();
  const double gamma = c.transform().gamma();
  const Vec3 e3xw(-x.omega.y(), x.omega.x(), 0.0);
  const Vec3 e3xwdot(-xdot.omega_dot.y(), xdot.omega_dot.x(), 0.0);
  const Vec3 nu1 = x.R * e3xw;
  const Vec3 nu1dot = xdot.R_dot * e3xw + x.R * e3xwdot;
  const Vec3 rw = p.r_w();
  Vec6 xidot;
  xidot.head<3>() = xdot.r_dot + gamma * (xdot.R_dot * rw) - ref.phi_dot;
  xidot.tail<3>() = xdot.v_dot + gamma * (xdot.R_dot * x.omega.cross(rw) + x.R * xdot.omega_dot.cross(rw)) -
                    ref.phi_ddot;
  const Vec6 xi = c.xi(x, ref);
  return nu1.dot(nu1dot) + 2.0 * c.k_p() * xi.dot(c.P() * xidot) - p.g / (p.l * gamma) * xdot.R_dot(2, 2);
}

Vec3 zero_dynamics_h(const VehicleParams& p, double alpha, double k_w, const Mat3& R, const Vec3& w, double b_w) {
  check_common(p, alpha, b_w);
  require_nonnegative(k_w, "k_w");
  require_rotation(R, "R");
  require_finite(w, "omega");
  const double gamma = 1.0 + alpha;
  const double a1 = (p.I_xx - p.I_yy) / p.I_zz;
  Vec3 h(w.y() * w.z(), -w.x() * w.z(), a1 * w.x() * w.y() - (k_w / p.I_zz) * w.z());
  h += (b_w * alpha / (p.m * gamma)) * Vec3(-w.x(), -w.y(), 0.0);  // hat(e3)^2 omega
  const Vec3 y = R.row(2).transpose();                             // R^T e3
  h += (p.g / (p.l * gamma)) * Vec3(-y.y(), y.x(), 0.0);            // hat(e3) R^T e3
  return h;
}

Mat36 zero_dynamics_g1(const VehicleParams& p, double alpha, const Mat36& K, const Mat3& R, double b_w) {
  check_common(p, alpha, b_w);
  require_finite(K, "K");
  require_rotation(R, "R");
  const double gamma = 1.0 + alpha;
  return (1.0 / (p.l * gamma)) * hat(Vec3::UnitZ()) * R.transpose() * lemma2_Y(p, K, b_w);
}

// --- equilibrium sets (21)-(22) and the distance (8) ------------------------------------------

namespace {
double set_sign(EquilibriumSet set) { return set == EquilibriumSet::upright ? 1.0 : -1.0; }

// y(psi) of equilibrium_point: R_psi = Rz(psi) S, r = phi0 - s gamma l e3, v = omega = 0.
State set_point(const VehicleParams& p, double alpha, EquilibriumSet set, double psi, const Vec3& phi0) {
  const double s = set_sign(set);
  const double c = std::cos(psi), n = std::sin(psi);
  State y;
  y.R << c, -s * n, 0.0,  //
      n, s * c, 0.0,      //
      0.0, 0.0, s;        // Rz(psi) diag(1, s, s)
  y.r = phi0 - s * (1.0 + alpha) * p.l * Vec3::UnitZ();
  return y;
}
}  // namespace

State equilibrium_point(const VehicleParams& p, double alpha, EquilibriumSet set, double psi, const Vec3& phi0) {
  p.validate();
  require_positive(alpha, "alpha");
  require_finite(psi, "psi");
  require_finite(phi0, "phi0");
  return set_point(p, alpha, set, psi, phi0);
}

namespace {
SetDistance set_distance_unchecked(const VehicleParams& p, double alpha, EquilibriumSet set, const State& x,
                                   const Vec3& phi0) {
  const double s = set_sign(set);
  // N = R_x S with S = diag(1, s, s); only N11 + N22 and N21 - N12 enter psi*.
  const double a = x.R(0, 0) + s * x.R(1, 1);
  const double b = x.R(1, 0) - s * x.R(0, 1);
  SetDistance out;
  out.psi = (a == 0.0 && b == 0.0) ? 0.0 : std::atan2(b, a);
  out.nearest = set_point(p, alpha, set, out.psi, phi0);
  out.distance = state_distance(x, out.nearest);
  return out;
}
}  // namespace

SetDistance equilibrium_set_distance(const VehicleParams& p, double alpha, EquilibriumSet set, const State& x,
                                     const Vec3& phi0) {
  p.validate();
  require_positive(alpha, "alpha");
  x.validate("x");
  require_finite(phi0, "phi0");
  return set_distance_unchecked(p, alpha, set, x, phi0);
}

}  // namespace vcpflight
