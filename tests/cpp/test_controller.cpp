// Sections 5.1, 6 and 7: the PFL controller (15), the adaptive law (30)-(31) and the
// tracking controller (33), checked through exact properties of the closed loop.
#include <gtest/gtest.h>

#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::testing;

namespace {
const VehicleParams kParams;

Vec6 closed_loop_xi_dot(const VcpController& c, const VehicleParams& plant, const State& x, const Input& u,
                        const Reference& ref) {
  const StateDerivative d = plant_derivative(plant, x, u);
  Vec6 e = eta_dot_chain_rule(c.transform(), x, d);
  e.head<3>() -= ref.phi_dot;
  e.tail<3>() -= ref.phi_ddot;
  return e;
}
VehicleParams with_b(double b) {
  VehicleParams p = kParams;
  p.b_w = b;
  return p;
}
}  // namespace

TEST(Controller, Eq15PflMakesTheOutputDynamicsLinear) {
  // Under (15) with the true b_w: eta_dot = (A_c - B_c K) eta (16), to rounding.
  for (double kc : {0.0, 3.0}) {
    const VcpController c(kParams, Gains::paper(kc));
    const Mat6 Acl = c.A_cl();
    double worst = 0;
    for (int i = 0; i < 300; ++i) {
      const State x = random_state();
      const Input u = c.pfl(x);
      worst = std::max(worst, rel_err(closed_loop_xi_dot(c, kParams, x, u, Reference()), Acl * c.transform().eta(x)));
    }
    EXPECT_LT(worst, 1e-9) << "k_c = " << kc;
  }
}

TEST(Controller, Eq33TrackingErrorIsLinearWithPerfectKnowledge) {
  // Under (33) with b_hat = b_w: xi_dot = (A_c - B_c K) xi.
  const VcpController c(kParams, Gains::paper(3.0));
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const State x = random_state();
    const Reference ref = random_reference();
    const AdaptiveOutput out = c.tracking(x, kParams.b_w, ref);
    EXPECT_LT(rel_err(out.u, c.pfl(x, ref)), 1e-15);
    worst = std::max(worst, rel_err(closed_loop_xi_dot(c, kParams, x, out.u, ref), c.A_cl() * c.xi(x, ref)));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Controller, Eq34ResidualForAWrongEstimate) {
  // xi_dot = (A_c - B_c K) xi - (b_w - b_hat) B_c (C1 (xi2 + phi_dot) + C2 omega).
  const VcpController c(kParams, Gains::paper(3.0));
  for (int i = 0; i < 200; ++i) {
    const State x = random_state();
    const Reference ref = random_reference();
    const double b_hat = uniform(0.8e-4, 8e-4);
    const AdaptiveOutput out = c.tracking(x, b_hat, ref);
    const Vec3 eps = c.transform().C1(x.R) * c.transform().eta2(x) + c.transform().C2(x.R) * x.omega;
    const Vec6 expected = c.A_cl() * c.xi(x, ref) - (kParams.b_w - b_hat) * vcp_B_c() * eps;
    EXPECT_LT(rel_err(closed_loop_xi_dot(c, kParams, x, out.u, ref), expected), 1e-9);
  }
}

TEST(Controller, YawTorqueIsMinusKwOmega3AndInvisibleToTheOutput) {
  const VcpController c(kParams, Gains::paper(0.0));
  for (int i = 0; i < 50; ++i) {
    const State x = random_state();
    const Input u = c.pfl(x);
    EXPECT_DOUBLE_EQ(u(3), -c.gains().k_w * x.omega.z());
    Input u2 = u;
    u2(3) += 1e-7;
    EXPECT_LT(rel_err(c.transform().A(x.R) * u2, c.transform().A(x.R) * u), 1e-15);
  }
}

TEST(Controller, Eq19And20ClosedLoopAttitudeDynamics) {
  // Under (15): omega_dot = h(R, omega) + g1(R) eta with the corrected (19)-(20)
  // (the damping b_w alpha / (m gamma), the yaw term k_w / I_zz).
  Gains gains = Gains::paper(3.0);
  gains.k_w = 2.3e-9;  // differs from I_zz, so that the k_w / I_zz erratum is visible
  const VcpController c(kParams, gains);
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const State x = random_state();
    const StateDerivative d = plant_derivative(kParams, x, c.pfl(x));
    const Vec3 model = zero_dynamics_h(kParams, gains.alpha, gains.k_w, x.R, x.omega, kParams.b_w) +
                       zero_dynamics_g1(kParams, gains.alpha, c.K(), x.R, kParams.b_w) * c.transform().eta(x);
    worst = std::max(worst, rel_err(model, d.omega_dot));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Controller, Eq19AsPrintedIsWrong) {
  // The printed damping b_w alpha / gamma (without the m) does not match the closed loop.
  const VcpController c(kParams, Gains::paper(0.0));
  const double alpha = 3, gamma = 4, b = kParams.b_w;
  for (int i = 0; i < 20; ++i) {
    const State x = random_state();
    const StateDerivative d = plant_derivative(kParams, x, c.pfl(x));
    const Vec3 g1eta = zero_dynamics_g1(kParams, alpha, c.K(), x.R, b) * c.transform().eta(x);
    const Vec3 h = zero_dynamics_h(kParams, alpha, c.gains().k_w, x.R, x.omega, b);
    const Vec3 e3sq_w(-x.omega.x(), -x.omega.y(), 0.0);
    const Vec3 h_printed = h + (b * alpha / gamma - b * alpha / (kParams.m * gamma)) * e3sq_w;
    EXPECT_LT(rel_err(h + g1eta, d.omega_dot), 1e-9);
    EXPECT_GT(rel_err(h_printed + g1eta, d.omega_dot), 1e-3);
  }
}

TEST(Controller, Eq32IdentityPinsF4) {
  // For b_hat != b_w: V_dot along the true closed loop minus V_dot with the plant's b_w set
  // to b_hat equals (b_w - b_hat) f4, to rounding. This checks f4 of (31) as corrected.
  for (double kc : {0.0, 3.0}) {
    const VcpController c(kParams, Gains::paper(kc));
    double worst = 0;
    for (int i = 0; i < 300; ++i) {
      const State x = random_state();
      const Reference ref = i % 2 ? random_reference() : Reference();
      const double b_hat = uniform(0.8e-4, 8e-4);
      const AdaptiveOutput out = c.tracking(x, b_hat, ref);
      const double vdot_true = lyapunov_V_dot(c, x, plant_derivative(kParams, x, out.u), ref);
      const double vdot_bhat = lyapunov_V_dot(c, x, plant_derivative(with_b(b_hat), x, out.u), ref);
      const double lhs = vdot_true - vdot_bhat, rhs = (kParams.b_w - b_hat) * out.f4;
      // relative to the size of the terms that cancel
      worst = std::max(worst, std::abs(lhs - rhs) / (std::abs(vdot_true) + std::abs(vdot_bhat) + std::abs(rhs)));
    }
    EXPECT_LT(worst, 1e-10) << "k_c = " << kc;
  }
}

TEST(Controller, Eq31F4AsPrintedFailsTheIdentity) {
  // The printed first term divides C1 eta2 by m a second time; it does not satisfy (32).
  const VcpController c(kParams, Gains::paper(0.0));
  const State x = random_state();
  const double b_hat = 1e-4;
  const AdaptiveOutput out = c.adaptive(x, b_hat);
  const VcpTransform& tf = c.transform();
  const Vec6 eta = tf.eta(x);
  const Vec3 PBeta = (c.P() * vcp_B_c()).transpose() * eta;
  const Vec3 vw = tf.cop_velocity(x);
  const double second = x.omega.dot(tf.inertia_inv().cwiseProduct(tf.r_w().cross(x.R.transpose() * vw)));
  const double printed = -2 * c.k_p() * PBeta.dot(tf.C1(x.R) * tf.eta2(x) / kParams.m + tf.C2(x.R) * x.omega) - second;
  const double corrected = -2 * c.k_p() * PBeta.dot(tf.C1(x.R) * tf.eta2(x) + tf.C2(x.R) * x.omega) - second;
  EXPECT_LT(rel_err(out.f4, corrected), 1e-12);
  EXPECT_GT(rel_err(out.f4, printed), 1e-3);
}

TEST(Controller, Eq31ProjectionKeepsTheEstimateInIb) {
  const VcpController c(kParams, Gains::paper(3.0));
  const double lo = c.gains().b_lower, hi = c.gains().b_upper, G = c.gains().Gamma;
  EXPECT_EQ(c.b_hat_dot(lo, -1.0), 0.0);
  EXPECT_EQ(c.b_hat_dot(lo, +1.0), G);
  EXPECT_EQ(c.b_hat_dot(hi, +1.0), 0.0);
  EXPECT_EQ(c.b_hat_dot(hi, -1.0), -G);
  EXPECT_EQ(c.b_hat_dot(0.5 * (lo + hi), 2.0), 2.0 * G);
  // the projected flow never points out of I_b, and the V1 cross term f4 b~ - b~ b_hat_dot / Gamma
  // of (32) is <= 0 for every b_w in I_b
  for (int i = 0; i < 500; ++i) {
    const State x = random_state();
    const double b_hat = i % 3 == 0 ? lo : (i % 3 == 1 ? hi : uniform(lo, hi));
    const AdaptiveOutput out = c.adaptive(x, b_hat);
    if (b_hat <= lo) {
      EXPECT_GE(out.b_hat_dot, 0.0);
    }
    if (b_hat >= hi) {
      EXPECT_LE(out.b_hat_dot, 0.0);
    }
    const double b = uniform(lo, hi), bt = b - b_hat;
    EXPECT_LE(out.f4 * bt - bt * out.b_hat_dot / G, 1e-12 * std::abs(out.f4 * bt));
  }
  // Euler integration of the projected law from random states stays inside I_b up to one step.
  double b_hat = lo;
  const double dt = 1e-4;
  for (int k = 0; k < 2000; ++k) {
    const AdaptiveOutput out = c.adaptive(random_state(), b_hat);
    const double next = b_hat + dt * out.b_hat_dot;
    b_hat = std::min(std::max(next, lo), hi);  // the simulator's clamp after a step
    EXPECT_TRUE(b_hat >= lo && b_hat <= hi);
  }
}

TEST(Controller, DefaultKpIsOnePercentAboveTheTheorem8Bound) {
  // Reference values of max_{b in I_b} lambda_M(S(b)) / lambda_m(Q_c) computed independently
  // with NumPy/SciPy on a 1001-point grid (docs/errata.md, N3: about 1.76e6 for k_c = 3).
  const VcpController c0(kParams, Gains::paper(0.0));
  const VcpController c3(kParams, Gains::paper(3.0));
  EXPECT_LT(rel_err(c0.k_p_bound(), 289910.1240231053), 1e-9);
  EXPECT_LT(rel_err(c3.k_p_bound(), 1737931.2982902818), 1e-9);
  EXPECT_DOUBLE_EQ(c3.k_p(), 1.01 * c3.k_p_bound());
  // an explicit k_p below the bound is refused unless the override is set
  Gains g = Gains::paper(3.0);
  g.k_p = 1e5;
  try {
    VcpController bad(kParams, g);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("gains.k_p must be > the Lemma 2 bound"), std::string::npos) << e.what();
  }
  g.allow_k_p_below_bound = true;
  EXPECT_EQ(VcpController(kParams, g).k_p(), 1e5);
}

TEST(Controller, GainsValidationNamesTheGain) {
  auto message = [](const Gains& g) -> std::string {
    try {
      g.validate();
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "";
  };
  Gains g;
  g.alpha = -1;
  EXPECT_EQ(message(g), "gains.alpha must be finite and > 0, got -1");
  g = Gains();
  g.Gamma = 0;
  EXPECT_EQ(message(g), "gains.Gamma must be finite and > 0, got 0");
  g = Gains();
  g.b_lower = 1e-3;
  EXPECT_NE(message(g).find("gains.b_lower must be < gains.b_upper"), std::string::npos);
  g = Gains();
  g.Q_c(0, 0) = -1;
  EXPECT_NE(message(g).find("gains.Q_c must be symmetric positive definite"), std::string::npos);
  g = Gains();
  g.R_c(0, 1) = 0.5;
  EXPECT_NE(message(g).find("not symmetric"), std::string::npos);
  g = Gains();
  g.k_c = -0.1;
  EXPECT_EQ(message(g), "gains.k_c must be finite and >= 0, got -0.1");
  g = Gains();
  g.k_w = NAN;
  EXPECT_EQ(message(g), "gains.k_w must be finite and >= 0, got nan");
  EXPECT_EQ(message(Gains()), "");
}

TEST(Controller, KpNotGivenSelectsTheBoundAndAGivenKpMustBePositive) {
  // not given (std::nullopt, the default): k_p_factor x the Theorem 8 bound
  Gains g = Gains::paper(0.0);
  EXPECT_FALSE(g.k_p.has_value());
  g.k_p_factor = 2.0;
  const VcpController c(kParams, g);
  EXPECT_DOUBLE_EQ(c.k_p(), 2.0 * c.k_p_bound());
  // a given value is used as it is; 0 (formerly "select from the bound"), negative, NaN and inf are refused
  g.k_p = 3.0 * c.k_p_bound();
  EXPECT_EQ(VcpController(kParams, g).k_p(), 3.0 * c.k_p_bound());
  for (double bad : {0.0, -1.0, double(NAN), double(INFINITY)}) {
    g.k_p = bad;
    try {
      g.validate();
      FAIL() << "expected InvalidArgument for k_p = " << bad;
    } catch (const InvalidArgument& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("gains.k_p must be finite and > 0 when given, got " + format_double(bad), 0), 0u) << msg;
      EXPECT_NE(msg.find("None"), std::string::npos) << msg;
    }
  }
}

TEST(Controller, StepsValidateTheirArguments) {
  const VcpController c;
  State x;
  x.R = 1.01 * Mat3::Identity();
  EXPECT_THROW(c.pfl(x), InvalidArgument);
  EXPECT_THROW(c.adaptive(State(), -1.0), InvalidArgument);
  Reference ref;
  ref.phi_ddot(2) = INFINITY;
  EXPECT_THROW(c.tracking(State(), 1e-4, ref), InvalidArgument);
}
