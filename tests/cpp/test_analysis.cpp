// Sections 5.2-5.3: V (23), P_v (24), V_dot (25), P_f (26), S (27) and Lemma 2.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::testing;

namespace {
const VehicleParams kParams;
double min_eig(const Mat9& M) { return Eigen::SelfAdjointEigenSolver<Mat9>(M).eigenvalues()(0); }
}  // namespace

TEST(Analysis, Eq23VDotIsTheDerivativeOfV) {
  // lyapunov_V_dot (chain rule) against finite differences of lyapunov_V along the plant flow.
  const VcpController c(kParams, Gains::paper(3.0));
  for (int i = 0; i < 40; ++i) {
    const State x = random_state();
    const Reference ref = i % 2 ? random_reference() : Reference();
    const Input u = random_input();
    const StateDerivative d = plant_derivative(kParams, x, u);
    // the reference moves too: phi(t) = phi + t phi_dot + t^2/2 phi_ddot
    auto V_at = [&](double t) {
      Reference r = ref;
      r.phi = ref.phi + t * ref.phi_dot + 0.5 * t * t * ref.phi_ddot;
      r.phi_dot = ref.phi_dot + t * ref.phi_ddot;
      return lyapunov_V(c, advance(x, d, t), r);
    };
    const double h = 1e-5;
    const double fd = (8 * (V_at(h) - V_at(-h)) - (V_at(2 * h) - V_at(-2 * h))) / (12 * h);
    const double an = lyapunov_V_dot(c, x, d, ref);
    EXPECT_LT(rel_err(fd, an), 1e-6) << fd << " vs " << an;
  }
}

TEST(Analysis, Eq25VDotUnderPflIsMinusNuPfNuMinusAPositiveTerm) {
  // Along (16)-(18): V_dot = -nu^T P_f nu - k_p eta^T (K^T R_c K + 2 k_c P) eta. The paper's (25)
  // states equality with -nu^T P_f nu; with P from the CARE the extra term (>= 0) remains, so
  // (25) holds as V_dot <= -nu^T P_f nu, which is all the proofs use.
  for (double kc : {0.0, 3.0}) {
    const VcpController c(kParams, Gains::paper(kc));
    const Mat9 Pf = lyapunov_P_f(kParams, 3.0, c.K(), c.gains().Q_c, c.k_p(), kParams.b_w);
    const Mat6 extra = c.k_p() * (c.K().transpose() * c.gains().R_c * c.K() + 2.0 * kc * c.P());
    for (int i = 0; i < 200; ++i) {
      const State x = random_state();
      const double vdot = lyapunov_V_dot(c, x, plant_derivative(kParams, x, c.pfl(x)));
      const Vec9 nu = lyapunov_nu(c, x);
      const Vec6 eta = nu.tail<6>();
      const double expected = -nu.dot(Pf * nu) - eta.dot(extra * eta);
      EXPECT_LT(std::abs(vdot - expected) / (std::abs(nu.dot(Pf * nu)) + std::abs(eta.dot(extra * eta))), 1e-10);
      EXPECT_LE(vdot, -nu.dot(Pf * nu) + 1e-12 * std::abs(nu.dot(Pf * nu)));
    }
  }
}

TEST(Analysis, Eq24PvAndEq23AtTheEquilibria) {
  const VcpController c(kParams, Gains::paper(0.0));
  const Mat9 Pv = lyapunov_P_v(c.P(), c.k_p());
  const Mat3 tl = Pv.topLeftCorner<3, 3>();
  const Mat6 br = Pv.bottomRightCorner<6, 6>();
  EXPECT_EQ(tl, Mat3(0.5 * Mat3::Identity()));
  EXPECT_EQ(br, Mat6(c.k_p() * c.P()));
  EXPECT_EQ(Pv.topRightCorner(3, 6).norm(), 0.0);
  // V vanishes on M_up (any yaw, VCP at the origin) and equals 2 g / (l gamma) on M_inv
  State up;
  up.R = axis_angle(Vec3::UnitZ(), 1.234);
  up.r = -c.transform().eta1(up);  // put the VCP at the origin
  EXPECT_LT(std::abs(lyapunov_V(c, up)), 1e-12);
  State inv;
  inv.R = axis_angle(Vec3::UnitX(), M_PI);
  inv.r = -c.transform().eta1(inv);
  EXPECT_LT(rel_err(lyapunov_V(c, inv), 2 * kParams.g / (kParams.l * 4.0)), 1e-12);
}

TEST(Analysis, Eq26And27SchurComplement) {
  // P_f > 0 iff k_p Q_c - S > 0: the Schur complement of the (1,1) block of P_f is k_p Q_c - S.
  const VcpController c(kParams, Gains::paper(3.0));
  for (double b : {0.8e-4, 2e-4, 8e-4}) {
    const double kp = 12345.0;
    const Mat9 Pf = lyapunov_P_f(kParams, 3.0, c.K(), c.gains().Q_c, kp, b);
    const Mat6 schur = Pf.bottomRightCorner<6, 6>() -
                       Pf.bottomLeftCorner<6, 3>() * Pf.topLeftCorner<3, 3>().inverse() * Pf.topRightCorner<3, 6>();
    const Mat6 S = lemma2_S(kParams, 3.0, c.K(), b);
    EXPECT_LT(rel_err(schur, kp * c.gains().Q_c - S), 1e-12);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat6>(S).eigenvalues()(0), -1e-9 * S.norm());  // S >= 0
  }
}

TEST(Analysis, Lemma2BoundIsSufficientAndTheExactThresholdIsSharp) {
  for (int trial = 0; trial < 30; ++trial) {
    Gains g = Gains::paper(trial % 2 ? 3.0 : 0.0);
    if (trial >= 2) {  // random gains
      const Mat6 L = Mat6::Random();
      g.Q_c = L * L.transpose() + 0.5 * Mat6::Identity();
      g.R_c = uniform(0.001, 1.0) * Mat3::Identity();
      g.alpha = uniform(0.5, 6.0);
      g.k_c = uniform(0.0, 5.0);
    }
    const VcpController c(kParams, g);
    const double b = uniform(g.b_lower, g.b_upper);
    const double bound = lemma2_bound(kParams, g.alpha, c.K(), g.Q_c, b);
    const double exact = lemma2_exact_threshold(kParams, g.alpha, c.K(), g.Q_c, b);
    auto pf_min = [&](double kp) { return min_eig(lyapunov_P_f(kParams, g.alpha, c.K(), g.Q_c, kp, b)); };
    EXPECT_LE(exact, bound * (1 + 1e-12));
    EXPECT_GT(pf_min(bound * 1.001), 0.0) << "trial " << trial;  // Lemma 2
    EXPECT_GT(pf_min(exact * 1.001), 0.0) << "trial " << trial;
    EXPECT_LT(pf_min(exact * 0.999), 0.0) << "trial " << trial;
    // the controller's k_p exceeds the bound for every b in I_b (Theorem 8)
    EXPECT_GT(c.k_p(), lemma2_bound(kParams, g.alpha, c.K(), g.Q_c, g.b_lower));
    EXPECT_GT(c.k_p(), lemma2_bound(kParams, g.alpha, c.K(), g.Q_c, g.b_upper));
  }
  // With Q_c = q I the Lemma 2 bound is exact: P_f is not positive definite just below it.
  Gains g = Gains::paper(0.0);
  g.Q_c = 50.0 * Mat6::Identity();
  const VcpController c(kParams, g);
  const double b = 2e-4;
  const double bound = lemma2_bound(kParams, g.alpha, c.K(), g.Q_c, b);
  EXPECT_LT(rel_err(bound, lemma2_exact_threshold(kParams, g.alpha, c.K(), g.Q_c, b)), 1e-12);
  EXPECT_GT(min_eig(lyapunov_P_f(kParams, g.alpha, c.K(), g.Q_c, 1.001 * bound, b)), 0.0);
  EXPECT_LT(min_eig(lyapunov_P_f(kParams, g.alpha, c.K(), g.Q_c, 0.999 * bound, b)), 0.0);
}

TEST(Analysis, Lemma2BoundMaxCoversTheInterval) {
  const VcpController c(kParams, Gains::paper(3.0));
  const double m = lemma2_bound_max(kParams, 3.0, c.K(), c.gains().Q_c, 0.8e-4, 8e-4, 1001);
  for (int i = 0; i < 200; ++i)
    EXPECT_LE(lemma2_bound(kParams, 3.0, c.K(), c.gains().Q_c, uniform(0.8e-4, 8e-4)), m * (1 + 1e-6));
  EXPECT_THROW(lemma2_bound_max(kParams, 3.0, c.K(), c.gains().Q_c, 8e-4, 1e-4, 11), InvalidArgument);
  EXPECT_THROW(lemma2_bound_max(kParams, 3.0, c.K(), c.gains().Q_c, 1e-4, 8e-4, 1), InvalidArgument);
}

TEST(Analysis, Eq23UncheckedFormMatchesV) {
  const VcpController c(kParams, Gains::paper(3.0));
  for (int i = 0; i < 100; ++i) {
    const State x = random_state();
    const Reference ref = random_reference();
    EXPECT_LT(rel_err(lyapunov_V_unchecked(c, x, c.xi(x, ref)), lyapunov_V(c, x, ref)), 1e-14);
  }
}

TEST(Analysis, ControllerOverloadsEqualTheUnpackedForms) {
  // Each overload taking the controller is the unpacked form at the controller's model, alpha,
  // Q_c, k_w, K, P and k_p, with the model's b_w when b_w is omitted: equal to the last bit.
  Gains g = Gains::paper(3.0);
  g.alpha = 2.5;
  g.k_w = 0.7e-9;
  VehicleParams model = kParams;
  model.b_w = 2.6e-4;
  const VcpController c(model, g);
  const double b = 3.1e-4;
  EXPECT_EQ(lyapunov_P_v(c), lyapunov_P_v(c.P(), c.k_p()));
  EXPECT_EQ(lyapunov_P_f(c), lyapunov_P_f(model, 2.5, c.K(), g.Q_c, c.k_p(), model.b_w));
  EXPECT_EQ(lyapunov_P_f(c, b), lyapunov_P_f(model, 2.5, c.K(), g.Q_c, c.k_p(), b));
  EXPECT_EQ(lemma2_S(c), lemma2_S(model, 2.5, c.K(), model.b_w));
  EXPECT_EQ(lemma2_S(c, b), lemma2_S(model, 2.5, c.K(), b));
  EXPECT_EQ(lemma2_bound(c, b), lemma2_bound(model, 2.5, c.K(), g.Q_c, b));
  EXPECT_EQ(lemma2_bound(c), lemma2_bound(model, 2.5, c.K(), g.Q_c, model.b_w));
  EXPECT_EQ(lemma2_bound_max(c), lemma2_bound_max(model, 2.5, c.K(), g.Q_c, g.b_lower, g.b_upper, g.k_p_grid));
  EXPECT_EQ(lemma2_exact_threshold(c, b), lemma2_exact_threshold(model, 2.5, c.K(), g.Q_c, b));
  for (int i = 0; i < 5; ++i) {
    const State x = random_state();
    EXPECT_EQ(zero_dynamics_h(c, x.R, x.omega), zero_dynamics_h(model, 2.5, 0.7e-9, x.R, x.omega, model.b_w));
    EXPECT_EQ(zero_dynamics_h(c, x.R, x.omega, b), zero_dynamics_h(model, 2.5, 0.7e-9, x.R, x.omega, b));
    EXPECT_EQ(zero_dynamics_g1(c, x.R, b), zero_dynamics_g1(model, 2.5, c.K(), x.R, b));
    for (EquilibriumSet set : {EquilibriumSet::upright, EquilibriumSet::inverted}) {
      const Vec3 phi0(0.01 * i, -0.02, 0.03);
      const State y = equilibrium_point(c, set, 0.3 * i, phi0), y0 = equilibrium_point(model, 2.5, set, 0.3 * i, phi0);
      EXPECT_EQ(y.r, y0.r);
      EXPECT_EQ(y.R, y0.R);
      EXPECT_EQ(equilibrium_set_distance(c, set, x, phi0).distance,
                equilibrium_set_distance(model, 2.5, set, x, phi0).distance);
    }
  }
  for (EquilibriumSet set : {EquilibriumSet::upright, EquilibriumSet::inverted}) {
    EXPECT_EQ(linearisation_eq29(c, set).A, linearisation_eq29(model, 2.5, 0.7e-9, set, model.b_w).A);
    EXPECT_EQ(linearisation_eq29(c, set, b).A, linearisation_eq29(model, 2.5, 0.7e-9, set, b).A);
  }
  // the escape rate against the root of lambda^2 + (b_w alpha / (m gamma)) lambda - g / (l gamma) = 0
  const double gamma = 3.5, d = b * 2.5 / (model.m * gamma), k = model.g / (model.l * gamma);
  const double lambda = 0.5 * (-d + std::sqrt(d * d + 4.0 * k));
  EXPECT_LT(rel_err(inverted_escape_rate(c, b), lambda), 1e-12) << inverted_escape_rate(c, b) << " vs " << lambda;
  // an omitted b_w is the model's; a bad one is refused naming b_w
  EXPECT_EQ(inverted_escape_rate(c), inverted_escape_rate(c, model.b_w));
  EXPECT_THROW(lemma2_bound(c, -1.0), InvalidArgument);
  try {
    lyapunov_P_f(c, 0.0);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("b_w"), std::string::npos) << e.what();
  }
}
