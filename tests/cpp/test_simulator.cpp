// Section 7.2: closed-loop simulation with CVODE.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::testing;

namespace {
const VehicleParams kPlant;
State tilted() {
  State x;
  x.r = Vec3(0, 0, 0.05);
  x.R = axis_angle(Vec3::UnitX(), M_PI / 4);
  return x;
}
}  // namespace

TEST(Simulator, PflErrorFollowsTheLinearFlowExactly) {
  // Under (15)/(33) with the true b_w, xi_dot = (A_c - B_c K) xi whatever the attitude does,
  // so xi(t) = expm(A_cl t) xi(0) along the whole simulated run, for a set point and for the
  // Lissajous curve alike.
  const VcpController c(kPlant, Gains::paper(3.0));
  SimulationOptions o;
  o.t_final = 2.0;
  o.output_dt = 0.05;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  for (int which = 0; which < 2; ++which) {
    const ReferenceTrajectory ref =
        which ? ReferenceTrajectory(Lissajous()) : ReferenceTrajectory(SetPoint{Vec3(0, 0, 0.3)});
    const Simulator sim(kPlant, c, ControllerKind::Pfl, ref, o);
    const SimulationResult r = sim.run(tilted(), kPlant.b_w);
    ASSERT_TRUE(r.success) << r.message;
    const Vec6 xi0 = r.xi_at(0);
    double worst = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const Mat6 E = (c.A_cl() * r.t[i]).exp();
      worst = std::max(worst, (r.xi_at(i) - E * xi0).norm() / xi0.norm());
    }
    EXPECT_LT(worst, 1e-7) << (which ? "Lissajous" : "set point");
  }
}

TEST(Simulator, OutputsAreOnSO3AndTheEstimateStaysInIb) {
  PaperScenario s = PaperScenario::make(3.0);
  s.options.t_final = 3.0;
  const SimulationResult r = s.run();
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_EQ(r.size(), 3001u);
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_LT(orthonormality_error(r.state(i).R), 1e-14);
    EXPECT_NEAR(r.state(i).R.determinant(), 1.0, 1e-14);
    EXPECT_NEAR(rot_to_quat(r.state(i).R).norm(), 1.0, 1e-15);
    EXPECT_NEAR(r.quaternion_norm[i], 1.0, 1e-7);  // the integrated quaternion before normalisation
    EXPECT_GE(r.b_hat[i], s.gains.b_lower);
    EXPECT_LE(r.b_hat[i], s.gains.b_upper);
    EXPECT_NEAR(r.t[i], 1e-3 * i, 1e-12);
  }
  EXPECT_GT(r.stats.steps, 0);
  EXPECT_GT(r.stats.rhs_evaluations, r.stats.steps);
}

TEST(Simulator, PackUnpackAndTheRightHandSideIsThePlantUnderTheControlLaw) {
  PaperScenario s = PaperScenario::make(3.0);
  const Simulator sim = s.simulator();
  for (int i = 0; i < 50; ++i) {
    const State x = random_state();
    const double b = uniform(s.gains.b_lower, s.gains.b_upper);
    double b2;
    const State y = Simulator::unpack(Simulator::pack(x, b), &b2);
    EXPECT_LT((y.R - x.R).norm(), 1e-14);
    EXPECT_EQ(b2, b);
    const double t = uniform(0, 10);
    const Simulator::Vector yd = sim.rhs(t, Simulator::pack(x, b));
    // the simulator sees the state through its quaternion: compare with that state
    const AdaptiveOutput out = sim.controller().tracking(y, b, evaluate(sim.reference(), t));
    const StateDerivative d = plant_derivative(kPlant, y, out.u);
    EXPECT_LT(rel_err(yd.segment<3>(7), d.v_dot), 1e-14);
    EXPECT_LT(rel_err(yd.segment<3>(10), d.omega_dot), 1e-14);
    EXPECT_EQ(yd(13), out.b_hat_dot);
    // dq/dt maps to dR/dt = R hat(omega)
    const Vec4 q = Simulator::pack(x, b).segment<4>(3);
    const double h = 1e-7;
    const Mat3 Rdot = (quat_to_rot(q + h * yd.segment<4>(3)) - quat_to_rot(q - h * yd.segment<4>(3))) / (2 * h);
    EXPECT_LT(rel_err(Rdot, d.R_dot), 1e-6);
  }
}

TEST(Simulator, DivergenceStopsTheRunAndKeepsWhatItComputed) {
  // PFL with a wrong drag model (b_w 0.4x the plant's) on the Lissajous run diverges.
  VehicleParams model = kPlant;
  model.b_w = 0.4 * kPlant.b_w;
  const Simulator sim(kPlant, VcpController(model, Gains::paper(3.0)), ControllerKind::Pfl, Lissajous());
  const SimulationResult r = sim.run(tilted(), model.b_w);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.flag_name, "CV_ROOT_RETURN");
  EXPECT_NE(r.message.find("the vehicle diverged at t = "), std::string::npos) << r.message;
  EXPECT_LT(r.t_end, 10.0);
  EXPECT_GT(r.size(), 100u);
  EXPECT_EQ(r.t[r.size() - 1], r.t_end);
  EXPECT_NEAR(
      std::max({r.state(r.size() - 1).r.norm(), r.state(r.size() - 1).v.norm(), r.state(r.size() - 1).omega.norm()}),
      1e4, 1e-3);
}

TEST(Simulator, TooMuchWorkIsReportedWithSundialsFlagName) {
  PaperScenario s = PaperScenario::make(0.0);
  s.options.output_times = {0.0, 10.0};
  s.options.max_steps = 200;  // the run needs ~10^4
  const SimulationResult r = s.run();
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.flag_name, "CV_TOO_MUCH_WORK");
  EXPECT_NE(r.message.find("CVODE stopped at t = "), std::string::npos) << r.message;
  EXPECT_GT(r.size(), 1u);  // the initial output and where it stopped
  EXPECT_GT(r.t_end, 0.0);
}

TEST(Simulator, SampledModeTracksLikeContinuousMode) {
  PaperScenario s = PaperScenario::make(3.0);
  s.options.t_final = 1.0;
  const SimulationResult cont = s.run();
  s.options.mode = ControlMode::Sampled;
  const SimulationResult samp = s.run();
  ASSERT_TRUE(samp.success) << samp.message;
  EXPECT_EQ(samp.stats.reinitialisations, 9999);
  ASSERT_EQ(samp.size(), cont.size());
  double worst = 0;
  for (std::size_t i = 0; i < cont.size(); ++i)
    worst = std::max(worst, ((cont.xi_at(i) - samp.xi_at(i)).head<3>()).norm());
  EXPECT_LT(worst, 2e-3);  // [m]
}

TEST(Simulator, BdfAgreesWithAdams) {
  PaperScenario s = PaperScenario::make(3.0);
  s.options.t_final = 1.0;
  s.options.rtol = 1e-10;
  s.options.atol = 1e-12;
  const SimulationResult a = s.run();
  s.options.method = Method::Bdf;
  const SimulationResult b = s.run();
  ASSERT_TRUE(b.success) << b.message;
  for (std::size_t i = 0; i < a.size(); i += 100) EXPECT_LT((a.state(i).r - b.state(i).r).norm(), 1e-7);
}

TEST(Simulator, OptionsAndInitialConditionsAreValidated) {
  SimulationOptions o;
  o.t_final = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = SimulationOptions();
  o.output_times = {0.0, 0.5, 0.4};
  EXPECT_THROW(o.validate(), InvalidArgument);
  o.output_times = {0.0, 11.0};
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = SimulationOptions();
  o.sample_rate = 0;
  EXPECT_THROW(o.validate(), InvalidArgument);
  o = SimulationOptions();
  o.rtol = NAN;
  EXPECT_THROW(o.validate(), InvalidArgument);
  const PaperScenario s = PaperScenario::make(0.0);
  const Simulator sim = s.simulator();
  EXPECT_THROW(sim.run(s.x0, 1e-3), InvalidArgument);  // b_hat0 outside I_b
  State bad = s.x0;
  bad.v(0) = INFINITY;
  EXPECT_THROW(sim.run(bad, s.b_hat0), InvalidArgument);
  // explicit output times are honoured
  PaperScenario s2 = PaperScenario::make(0.0);
  s2.options.t_final = 0.5;
  s2.options.output_times = {0.1, 0.25, 0.5};
  const SimulationResult r = s2.run();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.t[1], 0.25);
}
