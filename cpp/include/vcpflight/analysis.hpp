#pragma once
/// \file analysis.hpp
/// The stability analysis of sections 5.2-5.3 as computable objects: V (23) with P_v (24),
/// P_f (26), S (27), the Lemma 2 bound, and the closed-loop attitude dynamics h, g1 of
/// (19)-(20) with the errata of NOTES section 1.

#include "vcpflight/controller.hpp"
#include "vcpflight/dynamics.hpp"
#include "vcpflight/params.hpp"
#include "vcpflight/types.hpp"

namespace vcpflight {

/// Eq. (24): P_v = blkdiag(I_3 / 2, k_p P).
Mat9 lyapunov_P_v(const Mat6& P, double k_p);
/// Eq. (26): P_f = [[b_w alpha / (m gamma) I_3, Y / (2 l gamma)], [Y^T / (2 l gamma), k_p Q_c]]
/// with Y = (b_w / m) B_c^T - K, for the drag coefficient b_w given (b_hat in (32)).
Mat9 lyapunov_P_f(const VehicleParams& p, double alpha, const Mat36& K, const Mat6& Q_c, double k_p, double b_w);
/// Eq. (27): S = m / (4 b_w l^2 gamma alpha) Y^T Y, Y = (b_w / m) B_c^T - K.
Mat6 lemma2_S(const VehicleParams& p, double alpha, const Mat36& K, double b_w);
/// Lemma 2: lambda_M(S(b_w)) / lambda_m(Q_c); P_f is positive definite for k_p above it.
double lemma2_bound(const VehicleParams& p, double alpha, const Mat36& K, const Mat6& Q_c, double b_w);
/// Theorem 8: the maximum of lemma2_bound over n_grid points of [b_lower, b_upper] (both ends).
double lemma2_bound_max(const VehicleParams& p, double alpha, const Mat36& K, const Mat6& Q_c, double b_lower,
                        double b_upper, int n_grid = 1001);

/// The exact threshold behind Lemma 2: P_f(b_w) is positive definite iff k_p exceeds
/// lambda_M(Q_c^{-1/2} S(b_w) Q_c^{-1/2}) (P_f > 0 iff k_p Q_c - S > 0, the Schur complement).
/// Lemma 2's lambda_M(S) / lambda_m(Q_c) is an upper bound on it, equal when Q_c = q I.
double lemma2_exact_threshold(const VehicleParams& p, double alpha, const Mat36& K, const Mat6& Q_c, double b_w);

/// nu of (24) with eta replaced by xi: (R (e3 x omega), xi) in R^9.
Vec9 lyapunov_nu(const VcpController& c, const State& x, const Reference& ref = Reference());
/// Eq. (23): V = nu^T P_v nu + g / (l gamma) (1 - e3^T R e3), with xi = eta - (phi, phi_dot).
double lyapunov_V(const VcpController& c, const State& x, const Reference& ref = Reference());
/// dV/dt along a given state derivative (chain rule on (23)); ref.phi_dot and ref.phi_ddot
/// give d/dt of (phi, phi_dot).
double lyapunov_V_dot(const VcpController& c, const State& x, const StateDerivative& xdot,
                      const Reference& ref = Reference());

/// Eq. (19), corrected (NOTES section 1): h(R, omega) = (w2 w3, -w1 w3, a1 w1 w2 - (k_w / I_zz) w3)
/// + b_w alpha / (m gamma) hat(e3)^2 omega + g / (l gamma) hat(e3) R^T e3, a1 = (I_xx - I_yy) / I_zz.
Vec3 zero_dynamics_h(const VehicleParams& p, double alpha, double k_w, const Mat3& R, const Vec3& omega,
                     double b_w);
/// Eq. (20): g1(R) = 1 / (l gamma) hat(e3) R^T ((b_w / m) B_c^T - K).
Mat36 zero_dynamics_g1(const VehicleParams& p, double alpha, const Mat36& K, const Mat3& R, double b_w);

}  // namespace vcpflight
