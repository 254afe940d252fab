// The batch runner with plug-in controllers (batch.hpp, BatchRunner(study, PluginController)):
// the baselines called directly, a user controller through the slot, the outcome criteria and
// columns of a plug-in, and the VCP path untouched.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "batch_test_util.hpp"
#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::testing;

namespace {

// Random attitudes up to the whole of SO(3), random v and omega: some runs hover, some do not.
RegulationStudy plugin_study(double t_final) {
  RegulationStudy s;
  s.gains = Gains::paper(0.0);
  s.set_point = Vec3(0.1, -0.2, 0.3);
  s.v_max = 0.5;
  s.omega_max = 5.0;
  s.seed = 777;
  s.options.t_final = t_final;
  return s;
}

bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof(double)) == 0; }

// The outcome and settle time of a Simulator result by the criteria of batch.hpp, computed here
// from the trajectory with the baseline's CoM error (r - r_d, v) as xi.
struct HandOutcome {
  Outcome outcome;
  double settle_time;
};
HandOutcome classify(const SimulationResult& r, const OutcomeCriteria& c, const Vec3& r_d) {
  if (!r.success) return {Outcome::Failed, std::numeric_limits<double>::quiet_NaN()};
  std::size_t first_settled = 0;  // the output after the last one with tilt >= settle_tilt
  for (std::size_t i = 0; i < r.size(); ++i)
    if (!(tilt_angle(r.state(i).R) < c.settle_tilt)) first_settled = i + 1;
  const double settle = first_settled < r.size() ? r.t[first_settled] : std::numeric_limits<double>::quiet_NaN();
  const State& xf = r.state(r.size() - 1);
  Vec6 e;
  e << xf.r - r_d, xf.v;
  const double tilt = tilt_angle(xf.R);
  const bool still = e.norm() < c.xi_tol && xf.omega.head<2>().norm() < c.omega_xy_tol;
  const Outcome o = still && tilt < c.upright_tilt    ? Outcome::Upright
                    : still && tilt > c.inverted_tilt ? Outcome::Inverted
                                                      : Outcome::NotSettled;
  return {o, settle};
}

// The geometric baseline behind a virtual call, with an internal state z(0) = 2.5 that stays.
class UserGeometric : public ControllerBase {
 public:
  ControlOutput control(double t, const State& x, const Reference& ref, double z) const override {
    return c_.control(t, x, ref, z);
  }
  double initial_state() const override { return 2.5; }
  std::string name() const override { return "user-geometric"; }

 private:
  GeometricController c_;
};

}  // namespace

TEST(BatchPlugins, BaselinesGiveTheSimulatorsOutcomeAndSettleTimePerSample) {
  const RegulationStudy s = plugin_study(4.0);
  for (const PluginController& c : {PluginController(GeometricController()), PluginController(CascadeController())}) {
    const BatchRunner runner(s, c);
    EXPECT_EQ(runner.study().kind, ControllerKind::Plugin);
    ASSERT_TRUE(runner.regulated_com().has_value());
    const Vec3 r_d = s.set_point - 0.036 * Vec3::UnitZ();
    EXPECT_TRUE(runner.regulated_com()->isApprox(r_d, 1e-15));
    const Simulator sim(s.plant, c, SetPoint{s.set_point}, s.options);
    const auto rows = runner.run_range(0, 6, 2);
    int upright = 0;
    for (const RunSummary& row : rows) {
      const InitialCondition ic = runner.initial_condition(row.index);
      const SimulationResult r = sim.run(ic.x0, 0.0);
      const HandOutcome h = classify(r, s.criteria, r_d);
      SCOPED_TRACE(runner.controller_name() + " sample " + std::to_string(row.index));
      EXPECT_EQ(row.outcome, h.outcome) << row.message;
      EXPECT_TRUE(same_bits(row.settle_time, h.settle_time)) << row.settle_time << " vs " << h.settle_time;
      EXPECT_EQ(row.steps, r.stats.steps);
      EXPECT_EQ(row.tilt_final, tilt_angle(r.state(r.size() - 1).R));
      Vec6 e;
      e << r.state(r.size() - 1).r - r_d, r.state(r.size() - 1).v;
      EXPECT_EQ(row.xi_final, e.norm());
      EXPECT_EQ(row.b_hat0, 0.0);
      EXPECT_EQ(row.b_hat_final, 0.0);
      EXPECT_NEAR(row.dist_up_final,
                  std::sqrt(e.squaredNorm() + r.state(r.size() - 1).omega.squaredNorm() +
                            8.0 * std::pow(std::sin(0.5 * row.tilt_final), 2)),
                  1e-12);
      upright += row.outcome == Outcome::Upright;
    }
    EXPECT_GE(upright, 1) << runner.controller_name() << ": no run hovered, the comparison tests little";
  }
}

TEST(BatchPlugins, OneAndTwoThreadsGiveBitIdenticalTablesForEveryKindOfController) {
  const RegulationStudy s = plugin_study(2.0);
  for (const PluginController& c : {PluginController(GeometricController()), PluginController(CascadeController()),
                                    PluginController(std::make_shared<UserGeometric>())}) {
    const BatchRunner runner(s, c);
    const auto one = runner.run_range(0, 5, 1);
    const auto two = runner.run_range(0, 5, 2);
    ASSERT_EQ(one.size(), 5u);
    ASSERT_EQ(two.size(), 5u);
    for (std::size_t i = 0; i < one.size(); ++i) expect_identical(one[i], two[i]);
  }
}

TEST(BatchPlugins, AUserControllerThroughTheSlotRunsAsTheBuiltInLaw) {
  // the same law behind a virtual call: the same trajectory, so the same settle time, tilt and
  // steps; its xi is that of study.gains' VCP (not the CoM error: the outcomes may differ near
  // xi_tol) and its z is its own
  const RegulationStudy s = plugin_study(3.0);
  const BatchRunner builtin(s, GeometricController());
  const BatchRunner user(s, PluginController(std::make_shared<UserGeometric>()));
  EXPECT_EQ(user.controller_name(), "user-geometric");
  EXPECT_FALSE(user.regulated_com().has_value());
  const auto a = builtin.run_range(0, 4, 2);
  const auto b = user.run_range(0, 4, 2);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(same_bits(a[i].settle_time, b[i].settle_time));
    EXPECT_EQ(a[i].omega_final, b[i].omega_final);
    EXPECT_EQ(a[i].tilt_final, b[i].tilt_final);
    EXPECT_EQ(a[i].steps, b[i].steps);
    EXPECT_EQ(b[i].b_hat0, 2.5);
    EXPECT_EQ(b[i].b_hat_final, 2.5);
    const InitialCondition ic = user.initial_condition(static_cast<std::int64_t>(i));
    EXPECT_EQ(b[i].xi0, user.controller().xi(ic.x0, SetPoint{s.set_point}.at(0.0)).norm());
    EXPECT_EQ(b[i].dist_up0, regulation_set_distance(s.plant, s.gains.alpha, s.set_point, ic.x0, false));
  }
}

TEST(BatchPlugins, TheInitialConditionsDoNotDependOnTheController) {
  RegulationStudy s = plugin_study(1.0);
  s.kind = ControllerKind::Adaptive;
  const BatchRunner vcp(s);
  const BatchRunner geo(s, CascadeController());
  for (std::int64_t i = 0; i < 5; ++i) {
    const InitialCondition a = vcp.initial_condition(i), b = geo.initial_condition(i);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.x0.r, b.x0.r);
    EXPECT_EQ(a.x0.R, b.x0.R);
    EXPECT_EQ(a.x0.v, b.x0.v);
    EXPECT_EQ(a.x0.omega, b.x0.omega);
    EXPECT_EQ(b.b_hat0, 0.0);
  }
}

TEST(BatchPlugins, AHoveringBaselineEndsUprightAtItsCoMTarget) {
  // from a 30 degree tilt with the CoM target hovering: upright, xi = the CoM error ~ 0
  RegulationStudy s = plugin_study(6.0);
  const BatchRunner runner(s, GeometricController());
  const InitialCondition ic = runner.make_initial_condition(axis_angle(Vec3(1, 1, 0).normalized(), M_PI / 6));
  const RunSummary row = runner.run_one(ic, 0);
  EXPECT_EQ(row.outcome, Outcome::Upright) << row.message;
  EXPECT_LT(row.xi_final, 1e-4);
  EXPECT_LT(row.dist_up_final, 1e-3);
  EXPECT_NEAR(row.dist_inv_final, std::sqrt(8.0), 1e-3);
  EXPECT_TRUE(std::isfinite(row.settle_time));
  EXPECT_GT(row.settle_time, 0.0);
}

TEST(BatchPlugins, APluginKindWithoutAControllerAndANullUserControllerAreRefused) {
  RegulationStudy s;
  s.kind = ControllerKind::Plugin;
  EXPECT_THROW(BatchRunner{s}, InvalidArgument);
  EXPECT_THROW(BatchRunner(RegulationStudy(), PluginController(ControllerPtr())), InvalidArgument);
}
