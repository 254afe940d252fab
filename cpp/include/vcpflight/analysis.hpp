#pragma once
/// \file analysis.hpp
/// The stability analysis of sections 5.2-5.3 as computable objects: V (23) with P_v (24),
/// P_f (26), S (27), the Lemma 2 bound, the closed-loop attitude dynamics h, g1 of
/// (19)-(20) with the errata of NOTES section 1, and the equilibrium sets (21)-(22) with the
/// distance (8) to them.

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

// --- equilibrium sets (21)-(22) and the distance (8) ------------------------------------------

/// The two equilibrium sets of the closed loop (16)-(18) (section 5.2).
enum class EquilibriumSet {
  upright,   ///< M_up (21): e3^T R^T e3 = +1, i.e. R e3 = e3
  inverted,  ///< M_inv (22): e3^T R^T e3 = -1, i.e. R e3 = -e3
};

/// Eqs. (21)-(22) as subsets of D = TSE(3), for a VCP set point phi0 (the paper's sets are
/// phi0 = 0): the states y with eta1(y) = phi0, eta2(y) = 0, omega_y = 0 and R_y e3 = s e3
/// (s = +1 for M_up, -1 for M_inv), any yaw. With omega = 0, eta2 = v, so the set is the circle
///   y(psi) = (r_y, R_psi, 0, 0),  r_y = phi0 - gamma R_psi r_w = phi0 - s gamma l e3  (the same for every psi),
///   R_psi = Rz(psi) for M_up,  R_psi = Rz(psi) diag(1, -1, -1) = Rz(psi) Rx(pi) for M_inv,
/// with Rz(psi) = [[cos psi, -sin psi, 0], [sin psi, cos psi, 0], [0, 0, 1]] (the R_psi of the proof
/// of Theorem 5). This returns y(psi). Throws InvalidArgument for invalid p, alpha <= 0, or a
/// non-finite psi or phi0.
State equilibrium_point(const VehicleParams& p, double alpha, EquilibriumSet set, double psi = 0.0,
                        const Vec3& phi0 = Vec3::Zero());

/// The distance of a state to an equilibrium set and the point of the set that attains it.
struct SetDistance {
  double distance = 0.0;  ///< ||x||_M of Eq. (8) with the metric d of section 3
  State nearest;          ///< y(psi) in M with d(x, y) = distance
  double psi = 0.0;       ///< its yaw [rad] in [-pi, pi]; 0 when every yaw attains the infimum
};

/// Eq. (8): ||x||_M = inf_{y in M} d(x, y) for M = M_up (21) or M_inv (22) (as subsets of D, see
/// equilibrium_point), in closed form. Only the rotation term of d depends on the yaw psi:
///   d(x, y(psi))^2 = |r_x - r_y|^2 + |v_x|^2 + |omega_x|^2 + d_R(R_x, R_psi)^2,
///   d_R(R_x, R_psi)^2 = ||I - R_x^T R_psi||_F^2 = 6 - 2 tr(R_x^T R_psi)                       (Eq. (7))
///                     = 6 - 2 N33 - 2 (N11 + N22) cos psi - 2 (N21 - N12) sin psi,  N = R_x S,
/// with S = I for M_up and S = diag(1, -1, -1) for M_inv. The infimum is attained at
///   psi* = atan2(N21 - N12, N11 + N22),  min_psi d_R^2 = 6 - 2 N33 - 2 rho,  rho = hypot(N11 + N22, N21 - N12),
/// (every psi when rho = 0, i.e. R_x e3 = -s e3). N33 = s e3^T R_x e3. The distance is then evaluated
/// as d(x, y(psi*)) (state_distance), not from the closed-form sum, which would lose all digits near
/// the set to cancellation; its absolute error is a few ulps of 1.
///
/// The proof of Theorem 5 writes inf_psi d_R(R, R_psi) = 3 - r - e3^T R^T e3, r = rho: that is
/// inf_psi d_R^2 / 2, not inf_psi d_R. Throws InvalidArgument for invalid p, alpha, x or phi0.
SetDistance equilibrium_set_distance(const VehicleParams& p, double alpha, EquilibriumSet set, const State& x,
                                     const Vec3& phi0 = Vec3::Zero());

}  // namespace vcpflight
