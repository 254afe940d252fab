// Named scenarios: the paper's section 7.2 as printed and the authors' logged runs
// (github.com/pathyun/robobee, IEEETAC_robobee_drag_control_FL_tracking.py).
#include <gtest/gtest.h>

#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::testing;

TEST(Scenarios, PaperIsPaperScenarioUnchanged) {
  const PaperScenario p = PaperScenario::make(3.0);
  const Scenario s = Scenario::paper(3.0);
  EXPECT_EQ(s.name, "paper");
  EXPECT_EQ(s.kind, ControllerKind::Adaptive);
  EXPECT_TRUE(s.gains == p.gains);
  EXPECT_TRUE(s.plant == p.plant);
  EXPECT_TRUE(s.reference == p.reference);
  EXPECT_EQ(s.b_hat0, p.b_hat0);
  EXPECT_EQ(s.options.t_final, 10.0);
  // the printed numbers (section 7.2)
  EXPECT_EQ(s.gains.alpha, 3.0);
  EXPECT_EQ(s.gains.Q_c.diagonal(), (Vec6() << 100, 100, 100, 10, 10, 10).finished());
  EXPECT_EQ(s.gains.R_c, 0.01 * Mat3::Identity());
  EXPECT_EQ(s.plant.g, 9.81);
}

TEST(Scenarios, AuthorsLoggedGainsAndReferencePinnedToTheirCode) {
  for (double alpha : Scenario::authors_alphas()) {
    const Scenario s = Scenario::authors_logged(alpha);
    s.validate();
    EXPECT_EQ(s.name, "authors-logged");
    EXPECT_EQ(s.kind, ControllerKind::Pfl);  // b_w known
    EXPECT_EQ(s.gains.alpha, alpha);
    EXPECT_EQ(s.gains.k_c, 0.0);
    EXPECT_EQ(s.gains.Q_c, (Vec6() << 400, 400, 400, 100, 100, 100).finished().asDiagonal().toDenseMatrix());
    EXPECT_EQ(s.gains.R_c, Mat3::Identity());
    EXPECT_EQ(s.gains.k_w, 0.45e-9);  // k_yaw = Izz
    EXPECT_EQ(s.plant.g, 9.80);
    EXPECT_EQ(s.model.g, 9.80);
    EXPECT_EQ(s.model.b_w, s.plant.b_w);
    EXPECT_EQ(s.options.t_final, 13.0);
    EXPECT_EQ(s.x0.r, Vec3(0, 0, 0.05));
    EXPECT_LT((s.x0.R - axis_angle(Vec3::UnitX(), M_PI / 4)).norm(), 1e-15);
    EXPECT_TRUE(s.x0.v.isZero() && s.x0.omega.isZero());
    // their curve, as written in their code: x = r sin(2 pi t + pi/2), y = r sin(2 pi (2/3) t),
    // z = 0.30 + rw_l, with r = 0.1, or 0.1 - 1.2 rw_l for the alpha = 3 log
    const double r = alpha == 3.0 ? 0.1 - 1.2 * 9e-3 : 0.1;
    for (double t = 0.0; t <= 13.0; t += 0.37) {
      const Reference ref = s.reference.at(t);
      EXPECT_NEAR(ref.phi.x(), r * std::sin(2 * M_PI * t + M_PI / 2), 1e-15);
      EXPECT_NEAR(ref.phi.y(), r * std::sin(2 * M_PI * (2.0 / 3.0) * t), 1e-15);
      EXPECT_EQ(ref.phi.z(), 0.30 + 9e-3);
      EXPECT_NEAR(ref.phi_ddot.x(), -r * std::pow(2 * M_PI, 2) * std::sin(2 * M_PI * t + M_PI / 2), 1e-13);
      EXPECT_NEAR(ref.phi_ddot.y(), -r * std::pow(2 * M_PI * 2 / 3, 2) * std::sin(2 * M_PI * 2 / 3 * t), 1e-13);
    }
  }
  // the LQR gain of Q = diag(400 I, 100 I), R = I on the double integrator: per axis
  // k_p = sqrt(q_1 / r) = 20, k_d = sqrt(q_2 / r + 2 k_p) = sqrt(140) (hand computation)
  const VcpController c(Scenario::authors_logged(3.0).model, Scenario::authors_logged(3.0).gains);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c.K()(i, i), 20.0, 1e-9);
    EXPECT_NEAR(c.K()(i, i + 3), std::sqrt(140.0), 1e-9);
  }
}

TEST(Scenarios, NamedSelectsAndRejects) {
  EXPECT_EQ(Scenario::named("paper", 3.0).gains.k_c, 3.0);
  EXPECT_EQ(Scenario::named("authors-logged", 0.0, 5.0).gains.alpha, 5.0);
  EXPECT_THROW(Scenario::named("printed"), InvalidArgument);
  EXPECT_THROW(Scenario::named("paper", 0.0, 5.0), InvalidArgument);
  EXPECT_THROW(Scenario::named("authors-logged", 3.0), InvalidArgument);
  EXPECT_THROW(Scenario::authors_logged(0.0), InvalidArgument);
  EXPECT_THROW(Scenario::authors_logged(NAN), InvalidArgument);
  try {
    Scenario::named("printed");
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'printed'"), std::string::npos);
  }
}

TEST(Scenarios, AuthorsLoggedRunStaysUprightAndTracks) {
  // 4 s of the alpha = 3 run (CVODE): after the 45 degree start the body stays within 35
  // degrees of upright from 2 s on (measured 31.7), the thrust positive (the printed run needs
  // negative thrust), and the VCP error decays like the LQR closed loop, whose slow pole is
  // -2.2 1/s (s^2 + sqrt(140) s + 20): 5.5 mm at 2 s, below 0.5 mm from 3.5 s (measured 0.26)
  Scenario s = Scenario::authors_logged(3.0);
  s.options.t_final = 4.0;
  const SimulationResult res = s.run();
  ASSERT_TRUE(res.success) << res.message;
  double max_tilt = 0.0, err_late = 0.0, err_2s = 0.0, min_thrust = 1e9;
  for (std::size_t i = 0; i < res.size(); ++i) {
    min_thrust = std::min(min_thrust, res.input(i)(0));
    if (res.t[i] < 2.0) continue;
    max_tilt = std::max(max_tilt, std::acos(std::clamp(res.state(i).R(2, 2), -1.0, 1.0)));
    if (err_2s == 0.0) err_2s = res.xi_at(i).head<3>().norm();
    if (res.t[i] >= 3.5) err_late = std::max(err_late, res.xi_at(i).head<3>().norm());
  }
  EXPECT_LT(max_tilt, 35.0 * M_PI / 180.0);
  EXPECT_GT(min_thrust, 4.0);
  EXPECT_LT(err_late, 5e-4);
  EXPECT_LT(err_late, err_2s / 10.0);
}
