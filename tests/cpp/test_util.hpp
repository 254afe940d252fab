#pragma once
// Shared helpers for the GoogleTest suite: seeded random states and inputs, relative
// errors, and the derivative of a function along the plant flow by central differences.

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "vcpflight/vcpflight.hpp"

namespace vcpflight::testing {

inline std::mt19937_64& rng() {
  static std::mt19937_64 gen(20261213);
  return gen;
}

inline double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng()); }

inline Vec3 uniform3(double lo, double hi) { return Vec3(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)); }

/// A rotation uniformly distributed on SO(3) (normalised Gaussian quaternion).
inline Mat3 random_rotation() {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec4 q(n(rng()), n(rng()), n(rng()), n(rng()));
  return quat_to_rot(q);
}

/// A state with the magnitudes of a RoboBee in flight: |r| <= 1 m, |v| <= 2 m/s, |omega| <= 20 rad/s.
inline State random_state() {
  State x;
  x.r = uniform3(-1.0, 1.0);
  x.R = random_rotation();
  x.v = uniform3(-2.0, 2.0);
  x.omega = uniform3(-20.0, 20.0);
  return x;
}

/// An input of RoboBee magnitude: T in [0, 30] m/s^2, |tau| <= 2e-7 N m.
inline Input random_input() {
  Input u;
  u << uniform(0.0, 30.0), uniform3(-2e-7, 2e-7);
  return u;
}

inline Reference random_reference() {
  Reference ref;
  ref.phi = uniform3(-0.5, 0.5);
  ref.phi_dot = uniform3(-1.0, 1.0);
  ref.phi_ddot = uniform3(-30.0, 30.0);
  return ref;
}

/// One random argument set for a controller or plant call.
struct Sample {
  State x;
  Reference ref;
  double b_hat;  ///< in [g.b_lower, g.b_upper]
  Input u;
};

/// n random samples. b_hat is uniform in I_b = [g.b_lower, g.b_upper], except that every 16th
/// sample sits on one end of I_b and the 8th after it on the other, so the projection of (31)
/// is exercised too.
inline std::vector<Sample> random_samples(std::size_t n, const Gains& g) {
  std::vector<Sample> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    Sample& s = out[i];
    s.x = random_state();
    s.ref = random_reference();
    s.b_hat = i % 16 == 0 ? g.b_lower : i % 16 == 8 ? g.b_upper : uniform(g.b_lower, g.b_upper);
    s.u = random_input();
  }
  return out;
}

/// ||a - b|| / max(||a||, ||b||, floor).
template <class A, class B>
double rel_err(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, double floor = 1e-300) {
  return (a - b).norm() / std::max({a.norm(), b.norm(), floor});
}
inline double rel_err(double a, double b, double floor = 1e-300) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), floor});
}

/// x moved by h along the direction xdot: r, v, omega linearly, R by R exp(h hat(omega_eff))
/// with hat(omega_eff) = R^T R_dot, so that the path is tangent to the flow and stays on SO(3).
inline State advance(const State& x, const StateDerivative& d, double h) {
  State y;
  y.r = x.r + h * d.r_dot;
  y.v = x.v + h * d.v_dot;
  y.omega = x.omega + h * d.omega_dot;
  y.R = x.R * exp_so3(h * vee(x.R.transpose() * d.R_dot));
  return y;
}

/// d/dt f(x(t)) at t = 0 along a path tangent to xdot, by 4th-order central differences.
template <class F>
auto flow_derivative(F f, const State& x, const StateDerivative& d, double h) {
  return ((8.0 * (f(advance(x, d, h)) - f(advance(x, d, -h))) - (f(advance(x, d, 2 * h)) - f(advance(x, d, -2 * h)))) /
          (12.0 * h))
      .eval();
}
inline double flow_derivative_scalar(const std::function<double(const State&)>& f, const State& x,
                                     const StateDerivative& d, double h) {
  return (8.0 * (f(advance(x, d, h)) - f(advance(x, d, -h))) - (f(advance(x, d, 2 * h)) - f(advance(x, d, -2 * h)))) /
         (12.0 * h);
}

/// d/dt (eta1, eta2) along the plant flow by the chain rule on Eq. (9), from a state derivative.
inline Vec6 eta_dot_chain_rule(const VcpTransform& tf, const State& x, const StateDerivative& d) {
  const Vec3 rw = tf.r_w();
  const double g = tf.gamma();
  Vec6 e;
  e.head<3>() = d.r_dot + g * (d.R_dot * rw);
  e.tail<3>() = d.v_dot + g * (d.R_dot * x.omega.cross(rw) + x.R * d.omega_dot.cross(rw));
  return e;
}

}  // namespace vcpflight::testing
