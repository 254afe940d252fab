// The controller plug-in path of the Simulator (control_interface.hpp, PluginController): a
// user controller in the type-erased slot gives the trajectory of the built-in path bit for
// bit (PFL (15)/(33) and the geometric baseline, continuous and sampled), its internal state
// is integrated, and bad plug-ins are refused.
#include <memory>

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace vcpflight {
namespace {

// PFL (15)/(33) as a user controller: the VCP controller's own law behind a virtual call.
class UserPfl : public ControllerBase {
 public:
  explicit UserPfl(VcpController c) : c_(std::move(c)) {}
  ControlOutput control(double, const State& x, const Reference& ref, double) const override {
    ControlOutput o;
    o.u = c_.pfl_unchecked(x, ref);
    return o;
  }
  double initial_state() const override { return c_.params().b_w; }
  std::string name() const override { return "user pfl"; }

 private:
  VcpController c_;
};

// The geometric baseline behind a virtual call.
class UserGeometric : public ControllerBase {
 public:
  ControlOutput control(double t, const State& x, const Reference& ref, double z) const override {
    return c_.control(t, x, ref, z);
  }

 private:
  GeometricController c_;
};

// z_dot = 1: z(t) = t.
class Clock : public ControllerBase {
 public:
  ControlOutput control(double, const State&, const Reference&, double) const override {
    ControlOutput o;
    o.u(0) = 9.81;
    o.z_dot = 1.0;
    return o;
  }
  double initial_state() const override { return 0.5; }
};

void expect_identical(const SimulationResult& a, const SimulationResult& b) {
  ASSERT_TRUE(a.success) << a.message;
  ASSERT_TRUE(b.success) << b.message;
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_EQ(a.stats.rhs_evaluations, b.stats.rhs_evaluations);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.t[i], b.t[i]);
    ASSERT_TRUE(a.state(i).r == b.state(i).r && a.state(i).R == b.state(i).R && a.state(i).v == b.state(i).v &&
                a.state(i).omega == b.state(i).omega)
        << "at t = " << a.t[i];
    ASSERT_TRUE(a.input(i) == b.input(i)) << "at t = " << a.t[i];
    ASSERT_EQ(a.b_hat[i], b.b_hat[i]);
  }
}

SimulationOptions short_options(ControlMode mode) {
  SimulationOptions o;
  o.t_final = 1.0;
  o.output_dt = 0.01;
  o.mode = mode;
  o.sample_rate = 2000.0;
  return o;
}

TEST(Plugin, UserPflInTheTypeErasedSlotGivesTheBuiltInTrajectoryBitForBit) {
  const PaperScenario s = PaperScenario::make(3.0);
  const VcpController c(s.plant, s.gains);
  for (ControlMode mode : {ControlMode::Continuous, ControlMode::Sampled}) {
    const SimulationOptions o = short_options(mode);
    const SimulationResult builtin = Simulator(s.plant, c, ControllerKind::Pfl, s.reference, o).run(s.x0, 0.0);
    const Simulator user(s.plant, PluginController(std::make_shared<UserPfl>(c)), s.reference, o);
    EXPECT_EQ(user.kind(), ControllerKind::Plugin);
    EXPECT_EQ(user.controller_name(), "user pfl");
    expect_identical(builtin, user.run(s.x0, 0.0));
  }
}

TEST(Plugin, UserGeometricGivesTheBuiltInGeometricTrajectoryBitForBit) {
  const PaperScenario s = PaperScenario::make(0.0);
  for (ControlMode mode : {ControlMode::Continuous, ControlMode::Sampled}) {
    const SimulationOptions o = short_options(mode);
    const Simulator builtin(s.plant, PluginController(GeometricController()), s.reference, o);
    EXPECT_EQ(builtin.controller_name(), "geometric");
    const Simulator user(s.plant, PluginController(std::make_shared<UserGeometric>()), s.reference, o);
    expect_identical(builtin.run(s.x0, 0.0), user.run(s.x0, 0.0));
  }
}

TEST(Plugin, TheInternalStateIsIntegratedInBothModes) {
  for (ControlMode mode : {ControlMode::Continuous, ControlMode::Sampled}) {
    const Simulator sim(VehicleParams::robobee(), PluginController(std::make_shared<Clock>()), SetPoint(),
                        short_options(mode));
    const SimulationResult r = sim.run(State(), 123.0);  // b_hat0 is ignored: z(0) = initial_state()
    ASSERT_TRUE(r.success) << r.message;
    // sampled: the value held, that of the last sample before t (one Euler step of 1/2000 s each)
    const double lag = mode == ControlMode::Sampled ? 1.0 / 2000.0 : 0.0;
    for (std::size_t i = 1; i < r.size(); ++i) EXPECT_NEAR(r.b_hat[i], 0.5 + r.t[i] - lag, 1e-9) << r.t[i];
  }
}

TEST(Plugin, ControlAndRhsOfAPluginAreItsLawAfterTheLimits) {
  SimulationOptions o;
  o.limits = InputLimits::authors_code();
  const Simulator sim(VehicleParams::robobee(), PluginController(CascadeController()), SetPoint(), o);
  const State x = testing::random_state();
  const AdaptiveOutput c = sim.control(0.0, x, 0.0);
  EXPECT_TRUE(c.u == o.limits.apply(CascadeController().control(0.0, x, Reference()).u));
  const Simulator::Vector yd = sim.rhs(0.0, Simulator::pack(x, 0.0));
  EXPECT_EQ(yd(13), 0.0);
}

TEST(Plugin, ANullUserControllerAndAPluginKindForAVcpControllerAreRefused) {
  try {
    Simulator(VehicleParams::robobee(), PluginController(ControllerPtr()));
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "controller must be a controller, got a null pointer");
  }
  EXPECT_THROW(Simulator(VehicleParams::robobee(), VcpController(), ControllerKind::Plugin), InvalidArgument);
}

}  // namespace
}  // namespace vcpflight

namespace vcpflight {
namespace {

// Output times 0.05 k and samples at 0.001 j meet within rounding (0.05 * 3 > 0.001 * 150);
// such an output used to be left to the next sample, where CVODE refused it as too close to
// that sample's start (CV_TOO_CLOSE), and the run failed at t = 0.15 s.
TEST(Plugin, SampledOutputTimesWithinRoundingOfASampleTimeAreRecorded) {
  ASSERT_GT(0.05 * 3, 0.001 * 150);
  SimulationOptions o;
  o.t_final = 0.5;
  o.output_dt = 0.05;
  o.mode = ControlMode::Sampled;
  o.sample_rate = 1000.0;
  const PaperScenario s = PaperScenario::make(3.0);
  const SimulationResult r =
      Simulator(s.plant, VcpController(s.plant, s.gains), ControllerKind::Pfl, s.reference, o).run(s.x0, 0.0);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.size(), 11u);
}

}  // namespace
}  // namespace vcpflight
