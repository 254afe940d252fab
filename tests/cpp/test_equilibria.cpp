// Section 5.2: the equilibrium sets M_up (21) and M_inv (22) and the distance (8) to them.
#include <gtest/gtest.h>

#include <limits>

#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::testing;

namespace {
const VehicleParams kParams;
constexpr double kAlpha = 3.0;
constexpr double kGamma = 1.0 + kAlpha;
constexpr EquilibriumSet kSets[] = {EquilibriumSet::upright, EquilibriumSet::inverted};

double sign_of(EquilibriumSet set) { return set == EquilibriumSet::upright ? 1.0 : -1.0; }

// the body flipped by pi about its x axis and the position reflected through phi0: an isometry of
// (D, d) that exchanges M_up(phi0) and M_inv(phi0)
State flip(const State& x, const Vec3& phi0) {
  State y = x;
  y.r = 2.0 * phi0 - x.r;
  y.R = x.R * Vec3(1.0, -1.0, -1.0).asDiagonal();
  y.v = -x.v;
  return y;
}

}  // namespace

TEST(Equilibria, Eq21And22PointsLieInTheSetsAndHaveDistanceZeroForAnyYaw) {
  const VcpTransform tf(kParams, kAlpha);
  for (EquilibriumSet set : kSets) {
    for (int i = 0; i < 50; ++i) {
      const double psi = uniform(-M_PI, M_PI);
      const Vec3 phi0 = i % 2 ? uniform3(-1.0, 1.0) : Vec3::Zero();
      const State y = equilibrium_point(kParams, kAlpha, set, psi, phi0);
      // the definition (21)-(22): eta1 = phi0, eta2 = 0, omega = 0, e3^T R^T e3 = +-1
      EXPECT_LT((tf.eta1(y) - phi0).norm(), 1e-15);
      EXPECT_EQ(tf.eta2(y).norm(), 0.0);
      EXPECT_EQ(y.omega.norm(), 0.0);
      EXPECT_EQ(y.R(2, 2), sign_of(set));
      EXPECT_LT(orthonormality_error(y.R), 1e-15);
      EXPECT_NEAR(y.R.determinant(), 1.0, 1e-15);
      EXPECT_LT(std::abs(std::remainder(std::atan2(y.R(1, 0), y.R(0, 0)) - psi, 2 * M_PI)), 1e-15);  // the yaw
      const SetDistance d = equilibrium_set_distance(kParams, kAlpha, set, y, phi0);
      EXPECT_LT(d.distance, 1e-15);
      EXPECT_LT(std::abs(std::remainder(d.psi - psi, 2 * M_PI)), 1e-15);
      EXPECT_LT(state_distance(d.nearest, y), 1e-15);
    }
  }
}

TEST(Equilibria, Eq8DistanceMatchesBruteForceOverAFineYawGrid) {
  // ||x||_M = inf_psi d(x, y(psi)): the closed form against a grid of n yaws. On the grid
  // d^2(psi) = c - 2 rho cos(psi - psi*), so the grid minimum exceeds the infimum by at most
  // 2 rho (1 - cos(pi / n)) <= rho (pi / n)^2 with rho <= 2; the closed form must not exceed any grid value.
  const int n = 100000;
  for (EquilibriumSet set : kSets) {
    for (int i = 0; i < 12; ++i) {
      State x = random_state();
      if (i % 3 == 0) x.R = random_rotation() * axis_angle(Vec3::UnitX(), 1e-3);
      const Vec3 phi0 = i % 2 ? uniform3(-0.5, 0.5) : Vec3::Zero();
      const SetDistance d = equilibrium_set_distance(kParams, kAlpha, set, x, phi0);
      double brute = std::numeric_limits<double>::infinity();
      for (int k = 0; k < n; ++k) {
        const double psi = -M_PI + 2.0 * M_PI * k / n;
        brute = std::min(brute, state_distance(x, equilibrium_point(kParams, kAlpha, set, psi, phi0)));
      }
      EXPECT_LE(d.distance, brute * (1 + 1e-15)) << "set " << static_cast<int>(set) << " state " << i;
      EXPECT_LE(brute * brute - d.distance * d.distance, 2.0 * (M_PI / n) * (M_PI / n) + 1e-14);
      EXPECT_LT(std::abs(state_distance(x, d.nearest) - d.distance), 1e-15);
      // the documented sum: |r_x - r_y|^2 + |v|^2 + |omega|^2 + 6 - 2 N33 - 2 rho, N = R_x S
      const double s = sign_of(set);
      const Mat3 N = x.R * Vec3(1.0, s, s).asDiagonal();
      const double rho = std::hypot(N(0, 0) + N(1, 1), N(1, 0) - N(0, 1));
      const Vec3 r_y = phi0 - s * kGamma * kParams.l * Vec3::UnitZ();
      const double sum = (x.r - r_y).squaredNorm() + x.v.squaredNorm() + x.omega.squaredNorm() + 6.0 -
                         2.0 * N(2, 2) - 2.0 * rho;
      EXPECT_LT(rel_err(d.distance * d.distance, sum), 1e-13);
    }
  }
}

TEST(Equilibria, Eq8DistanceIsPositiveOffTheSetsAndAccurateNearThem) {
  // From y(psi0) tilted by theta about a horizontal body axis, with r kept at r_y: the nearest yaw
  // is psi0 and d_R = ||I - Rx(theta)||_F = 2 sqrt(2) sin(theta / 2); v and omega add in quadrature.
  // For theta = 1e-9 the closed-form sum 6 - 2 N33 - 2 rho would keep no digit (its rounding is
  // ~1e-15 in d^2, i.e. ~3e-8 in d); the distance must be right to 1e-12 relative, up to the
  // ~1e-16 absolute with which the entries of R_x = R_y exp(theta hat(a)) are themselves known.
  for (EquilibriumSet set : kSets) {
    for (double theta : {1e-12, 1e-9, 1e-6, 1e-3, 0.3, 1.5, 3.0}) {
      for (int i = 0; i < 5; ++i) {
        const double psi0 = uniform(-M_PI, M_PI);
        const Vec3 phi0 = uniform3(-0.5, 0.5);
        State x = equilibrium_point(kParams, kAlpha, set, psi0, phi0);
        const Vec3 axis(std::cos(uniform(0, 2 * M_PI)), std::sin(uniform(0, 2 * M_PI)), 0.0);
        x.R = x.R * axis_angle(axis.normalized(), theta);
        const double dR = 2.0 * std::sqrt(2.0) * std::sin(theta / 2.0);
        const SetDistance d = equilibrium_set_distance(kParams, kAlpha, set, x, phi0);
        EXPECT_GT(d.distance, 0.0);
        EXPECT_LT(std::abs(d.distance - dR), 1e-12 * dR + 1e-15) << "theta " << theta;
        x.v = theta * Vec3(1.0, -2.0, 0.5);
        x.omega = theta * Vec3(0.0, 3.0, -1.0);
        const double expected = std::sqrt(dR * dR + x.v.squaredNorm() + x.omega.squaredNorm());
        EXPECT_LT(std::abs(equilibrium_set_distance(kParams, kAlpha, set, x, phi0).distance - expected),
                  1e-12 * expected + 1e-15);
      }
    }
  }
  // a yaw-only rotation stays in the set; a velocity alone moves off it by |v|
  State x = equilibrium_point(kParams, kAlpha, EquilibriumSet::upright, 0.2);
  x.R = axis_angle(Vec3::UnitZ(), 2.5) * x.R;
  EXPECT_LT(equilibrium_set_distance(kParams, kAlpha, EquilibriumSet::upright, x).distance, 1e-15);
  x.v = Vec3(0.0, 0.0, 1e-7);
  EXPECT_LT(rel_err(equilibrium_set_distance(kParams, kAlpha, EquilibriumSet::upright, x).distance, 1e-7), 1e-12);
}

TEST(Equilibria, Eq8DistancesOfAStateAndItsFlipAreExchanged) {
  // flip(x) = (2 phi0 - r, R diag(1, -1, -1), -v, omega) is an isometry of d that maps M_up(phi0) onto
  // M_inv(phi0) and back, so ||flip(x)||_up = ||x||_inv and ||flip(x)||_inv = ||x||_up.
  for (int i = 0; i < 100; ++i) {
    const State x = random_state();
    const Vec3 phi0 = i % 2 ? uniform3(-0.5, 0.5) : Vec3::Zero();
    const State y = flip(x, phi0);
    auto dist = [&](EquilibriumSet set, const State& z) {
      return equilibrium_set_distance(kParams, kAlpha, set, z, phi0).distance;
    };
    EXPECT_LT(rel_err(dist(EquilibriumSet::upright, y), dist(EquilibriumSet::inverted, x)), 1e-14);
    EXPECT_LT(rel_err(dist(EquilibriumSet::inverted, y), dist(EquilibriumSet::upright, x)), 1e-14);
    EXPECT_NE(dist(EquilibriumSet::upright, x), dist(EquilibriumSet::inverted, x));
  }
  // from a point of M_up, M_inv is at sqrt((2 gamma l)^2 + 8): the VCP offset flips and d_R^2 = 8
  for (double psi : {0.0, 1.0, -2.5}) {
    const State up = equilibrium_point(kParams, kAlpha, EquilibriumSet::upright, psi);
    const double expected = std::sqrt(std::pow(2.0 * kGamma * kParams.l, 2) + 8.0);
    EXPECT_LT(rel_err(equilibrium_set_distance(kParams, kAlpha, EquilibriumSet::inverted, up).distance, expected),
              1e-15);
    EXPECT_LT(rel_err(equilibrium_set_distance(kParams, kAlpha, EquilibriumSet::upright, flip(up, Vec3::Zero())).distance,
                      expected),
              1e-15);
  }
}

TEST(Equilibria, Theorem5ProofFormulaIsHalfTheSquaredRotationDistance) {
  // The proof of Theorem 5 prints inf_psi d_R(R, R_psi) = 3 - r - e3^T R^T e3, r = ((a1 + b2)^2 +
  // (a2 - b1)^2)^(1/2) with a, b the first two columns of R^T. It is inf_psi d_R^2 / 2; as printed
  // (without the square and the 1/2) it is wrong. Also its inequality 1 - e3^T R^T e3 <= inf tr(I - R^T R_psi).
  double worst_printed = 0.0;
  for (int i = 0; i < 200; ++i) {
    State x = equilibrium_point(kParams, kAlpha, EquilibriumSet::upright);  // r at r_y, v = omega = 0
    x.R = random_rotation();
    const Vec3 a = x.R.transpose().col(0), b = x.R.transpose().col(1);
    const double r = std::hypot(a(0) + b(1), a(1) - b(0));
    const double printed = 3.0 - r - x.R(2, 2);
    const double dR = equilibrium_set_distance(kParams, kAlpha, EquilibriumSet::upright, x).distance;
    EXPECT_LT(std::abs(dR * dR / 2.0 - printed), 1e-13);
    EXPECT_GE(dR * dR / 2.0, 1.0 - x.R(2, 2) - 1e-15);
    worst_printed = std::max(worst_printed, std::abs(dR - printed));
  }
  EXPECT_GT(worst_printed, 0.1);
}

TEST(Equilibria, RejectsBadArguments) {
  EXPECT_THROW(equilibrium_point(kParams, -1.0, EquilibriumSet::upright), InvalidArgument);
  EXPECT_THROW(equilibrium_point(kParams, kAlpha, EquilibriumSet::upright, std::nan("")), InvalidArgument);
  State x;
  x.R = 1.1 * Mat3::Identity();
  EXPECT_THROW(equilibrium_set_distance(kParams, kAlpha, EquilibriumSet::upright, x), InvalidArgument);
  try {
    equilibrium_set_distance(kParams, kAlpha, EquilibriumSet::inverted, State(), Vec3(0.0, std::nan(""), 0.0));
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("phi0 must be finite"), std::string::npos) << e.what();
  }
}
