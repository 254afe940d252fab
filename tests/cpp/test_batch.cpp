// Theorems 7 and 8 by Monte Carlo: the batch runner (batch.hpp).
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "batch_test_util.hpp"
#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::testing;

namespace {

RegulationStudy short_study(ControllerKind kind, double t_final) {
  RegulationStudy s;
  s.gains = Gains::paper(0.0);
  s.kind = kind;
  s.set_point = Vec3(0.1, -0.2, 0.3);
  s.v_max = 0.5;
  s.omega_max = 5.0;
  s.random_b_hat = true;
  s.seed = 12345;
  s.options.t_final = t_final;
  return s;
}

// rotation by pi about x, exactly: R e3 = -e3, the inverted attitude (axis_angle(e1, pi) is off
// by sin(pi) = 1.2e-16 in floating point)
const Mat3 kInverted = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();

}  // namespace

TEST(Batch, OneAndTwoThreadsGiveBitIdenticalSummaries) {
  // the adaptive law (31) with projection events, random v, omega and b_hat(0): the hardest case
  const BatchRunner runner(short_study(ControllerKind::Adaptive, 2.0));
  const auto one = runner.run_range(0, 6, 1);
  const auto two = runner.run_range(0, 6, 2);
  ASSERT_EQ(one.size(), 6u);
  ASSERT_EQ(two.size(), 6u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].index, static_cast<std::int64_t>(i));
    EXPECT_NE(one[i].outcome, Outcome::Failed) << one[i].message;
    EXPECT_GT(one[i].steps, 0);
    EXPECT_GT(one[i].wall_time, 0.0);
    expect_identical(one[i], two[i]);
  }
}

TEST(Batch, SampleDependsOnlyOnSeedAndIndexNotOnChunking) {
  const BatchRunner runner(short_study(ControllerKind::Pfl, 1.0));
  const auto whole = runner.run_range(0, 5, 2);
  auto part = runner.run_range(0, 2, 1);
  const auto rest = runner.run_range(2, 3, 2);
  part.insert(part.end(), rest.begin(), rest.end());
  const auto picked = runner.run_indices({4, 1, 3}, 2);
  for (std::size_t i = 0; i < whole.size(); ++i) expect_identical(whole[i], part[i]);
  expect_identical(picked[0], whole[4]);
  expect_identical(picked[1], whole[1]);
  expect_identical(picked[2], whole[3]);

  // the initial conditions themselves: the same index gives the same draw, from its own seed
  for (std::int64_t i : {0, 7, 1000000}) {
    const InitialCondition a = runner.initial_condition(i), b = runner.initial_condition(i);
    EXPECT_EQ(a.seed, sample_seed(12345, i));
    EXPECT_EQ((a.x0.R - b.x0.R).norm(), 0.0);
    EXPECT_EQ((a.x0.omega - b.x0.omega).norm(), 0.0);
  }
  // another master seed, another sample; the per-sample seeds of one master seed are distinct
  RegulationStudy other = short_study(ControllerKind::Pfl, 1.0);
  other.seed = 12346;
  EXPECT_GT((BatchRunner(other).initial_condition(3).x0.R - runner.initial_condition(3).x0.R).norm(), 1e-3);
  std::set<std::uint64_t> seeds;
  for (std::int64_t i = 0; i < 100000; ++i) seeds.insert(sample_seed(12345, i));
  EXPECT_EQ(seeds.size(), 100000u);
  // the attitude of sample i does not depend on v_max or omega_max (every variate is always drawn)
  RegulationStudy still = short_study(ControllerKind::Pfl, 1.0);
  still.v_max = still.omega_max = 0.0;
  EXPECT_EQ((BatchRunner(still).initial_condition(9).x0.R - runner.initial_condition(9).x0.R).norm(), 0.0);
  EXPECT_EQ(BatchRunner(still).initial_condition(9).x0.v.norm(), 0.0);
}

TEST(Batch, InitialConditionsFollowTheStudysDistribution) {
  // Haar measure on SO(3): the thrust axis R e3 is uniform on S^2, so its z component is
  // uniform on [-1, 1] (Archimedes) and its azimuth uniform; v uniform in the ball: (|v|/v_max)^3
  // uniform on [0, 1]; b_hat(0) uniform in I_b. Kolmogorov-Smirnov distances for n = 20000
  // (the 0.1% critical value is 1.95 / sqrt(n) = 0.0138).
  RegulationStudy s = short_study(ControllerKind::Adaptive, 1.0);
  s.vcp_offset = Vec3(0.01, 0.02, -0.03);
  const BatchRunner runner(s);
  const int n = 20000;
  std::vector<double> z(n), azimuth(n), v3(n), w3(n), b(n);
  for (int i = 0; i < n; ++i) {
    const InitialCondition ic = runner.initial_condition(i);
    ASSERT_LT(orthonormality_error(ic.x0.R), 1e-14);
    const Vec3 axis = ic.x0.R.col(2);
    z[i] = (axis.z() + 1.0) / 2.0;
    azimuth[i] = (std::atan2(axis.y(), axis.x()) + M_PI) / (2 * M_PI);
    v3[i] = std::pow(ic.x0.v.norm() / s.v_max, 3);
    w3[i] = std::pow(ic.x0.omega.norm() / s.omega_max, 3);
    b[i] = (ic.b_hat0 - s.gains.b_lower) / (s.gains.b_upper - s.gains.b_lower);
    // the VCP starts at phi0 + offset
    const Vec3 eta1 = runner.controller().transform().eta1(ic.x0);
    ASSERT_LT((eta1 - (s.set_point + s.vcp_offset)).norm(), 1e-15);
  }
  for (auto* u : {&z, &azimuth, &v3, &w3, &b}) {
    std::sort(u->begin(), u->end());
    double ks = 0.0;
    for (int i = 0; i < n; ++i)
      ks = std::max({ks, std::abs((*u)[i] - double(i) / n), std::abs((*u)[i] - double(i + 1) / n)});
    EXPECT_LT(ks, 0.0138);
    EXPECT_GE(u->front(), 0.0);
    EXPECT_LE(u->back(), 1.0);
  }
}

TEST(Batch, RegulationSetDistanceIsTheInfimumOfEq8) {
  // brute force: min over the yaw psi of Eq. (8) to the points of M_up / M_inv, by state_distance
  const VehicleParams p;
  const double alpha = 3.0;
  const Vec3 phi0(0.1, 0.2, 0.3);
  for (int k = 0; k < 40; ++k) {
    State x = random_state();
    if (k == 0) x.R = Mat3::Identity();
    if (k == 1) x.R = kInverted;
    for (bool inverted : {false, true}) {
      double best = 1e300;
      double best_psi = 0.0;
      auto dist = [&](double psi) {
        State y;
        y.R = axis_angle(Vec3::UnitZ(), psi) * (inverted ? kInverted : Mat3::Identity());
        y.r = phi0 - (1 + alpha) * y.R * p.r_w();
        return state_distance(x, y);
      };
      for (int j = 0; j < 3600; ++j) {
        const double psi = 2 * M_PI * j / 3600;
        if (dist(psi) < best) best = dist(psi), best_psi = psi;
      }
      for (double h = 2 * M_PI / 3600; h > 1e-12; h /= 2)  // refine
        for (double psi : {best_psi - h, best_psi + h})
          if (dist(psi) < best) best = dist(psi), best_psi = psi;
      EXPECT_NEAR(regulation_set_distance(p, alpha, phi0, x, inverted), best, 1e-10 * std::max(1.0, best));
    }
  }
  // on the sets: 0; between them: the attitude term 8 = 2 sqrt(2)^2 plus the CoM offset (2 gamma l)^2
  const BatchRunner runner{RegulationStudy{}};
  const State up = runner.make_initial_condition(axis_angle(Vec3::UnitZ(), 0.7)).x0;
  const State inv = runner.make_initial_condition(axis_angle(Vec3::UnitZ(), -1.1) * kInverted).x0;
  EXPECT_LT(regulation_set_distance(p, alpha, Vec3::Zero(), up, false), 1e-15);
  EXPECT_LT(regulation_set_distance(p, alpha, Vec3::Zero(), inv, true), 1e-15);
  const double between = std::sqrt(8.0 + std::pow(2 * (1 + alpha) * p.l, 2));
  EXPECT_NEAR(regulation_set_distance(p, alpha, Vec3::Zero(), inv, false), between, 1e-14);
}

TEST(Batch, InvertedRestIsAnEquilibriumAndATinyPerturbationGoesUpright) {
  // Theorems 7 and 8: M_inv (22) is a set of equilibria, unstable (two positive eigenvalues of (29)).
  for (ControllerKind kind : {ControllerKind::Pfl, ControllerKind::Adaptive}) {
    RegulationStudy s;
    s.kind = kind;
    s.set_point = Vec3(0.0, 0.0, 0.3);
    s.options.t_final = 20.0;
    const BatchRunner runner(s);
    const auto res =
        runner.run_initial_conditions({runner.make_initial_condition(kInverted),
                                       runner.make_initial_condition(axis_angle(Vec3::UnitX(), M_PI - 1e-6)),
                                       runner.make_initial_condition(axis_angle(Vec3::UnitX(), M_PI - 0.3)),
                                       runner.make_initial_condition(axis_angle(Vec3::UnitX(), M_PI))},
                                      2);
    const char* name = kind == ControllerKind::Pfl ? "pfl" : "adaptive";
    EXPECT_EQ(res[0].outcome, Outcome::Inverted) << name << ": " << outcome_name(res[0].outcome);
    EXPECT_EQ(res[0].tilt_final, M_PI) << name;  // exactly: the right-hand side vanishes there
    EXPECT_LT(res[0].dist_inv_final, 1e-12) << name;
    EXPECT_TRUE(std::isnan(res[0].settle_time)) << name;
    for (int i : {1, 2, 3}) {
      EXPECT_EQ(res[i].outcome, Outcome::Upright) << name << " " << i << ": " << outcome_name(res[i].outcome);
      EXPECT_LT(res[i].dist_up_final, 1e-3) << name;
      EXPECT_LT(res[i].settle_time, 15.0) << name;
    }
    // escaping takes ~ln(1 / tilt error) / 15.6 1/s (the unstable eigenvalue of (29)): from the
    // rounding of axis_angle(e1, pi) (1.2e-16 rad) longer than from 1e-6 rad, longer than from 0.3 rad
    EXPECT_GT(res[1].settle_time, res[2].settle_time + 0.4) << name;
    EXPECT_GT(res[3].settle_time, res[1].settle_time + 1.0) << name;
    EXPECT_NEAR(res[1].tilt0, M_PI - 1e-6, 1e-12);
  }
}

TEST(Batch, AFailedRunIsRecordedAndTheOthersGoOn) {
  RegulationStudy s;
  s.kind = ControllerKind::Pfl;
  s.options.t_final = 3.0;
  const BatchRunner runner(s);
  std::vector<InitialCondition> ics;
  for (int i = 0; i < 5; ++i) ics.push_back(runner.initial_condition(i));
  ics[2].x0.omega = Vec3(1e200, 0, 0);  // finite, but omega^2 overflows: the right-hand side is not finite
  const auto res = runner.run_initial_conditions(ics, 2);
  ASSERT_EQ(res.size(), 5u);
  EXPECT_EQ(res[2].outcome, Outcome::Failed);
  EXPECT_NE(res[2].message.find("non-finite"), std::string::npos) << res[2].message;
  EXPECT_FALSE(res[2].flag_name.empty());
  EXPECT_TRUE(std::isnan(res[2].settle_time));
  for (int i : {0, 1, 3, 4}) {
    EXPECT_NE(res[i].outcome, Outcome::Failed) << i << ": " << res[i].message;
    EXPECT_TRUE(res[i].message.empty());
    EXPECT_NEAR(res[i].t_end, 3.0, 1e-12);
  }

  // too few steps allowed: every run fails with CV_TOO_MUCH_WORK, and every one is recorded
  s.options.max_steps = 3;
  const auto starved = BatchRunner(s).run_range(0, 4, 2);
  ASSERT_EQ(starved.size(), 4u);
  for (const RunSummary& r : starved) {
    EXPECT_EQ(r.outcome, Outcome::Failed);
    EXPECT_EQ(r.flag_name, "CV_TOO_MUCH_WORK") << r.message;
    EXPECT_LT(r.t_end, 3.0);
  }
}

TEST(Batch, SummaryAgreesWithADirectSimulation) {
  // the summary is what the simulator computes, classified: check it against a run by hand
  RegulationStudy s = short_study(ControllerKind::Adaptive, 10.0);
  const BatchRunner runner(s);
  const InitialCondition ic = runner.initial_condition(3);
  const RunSummary sum = runner.run_one(ic, 3);
  const Simulator sim(s.plant, VcpController(s.plant, s.gains), s.kind, SetPoint{s.set_point}, s.options);
  const SimulationResult r = sim.run(ic.x0, ic.b_hat0);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(sum.steps, r.stats.steps);
  EXPECT_EQ(sum.tilt_final, tilt_angle(r.state(r.size() - 1).R));
  EXPECT_EQ(sum.b_hat_final, r.b_hat[r.size() - 1]);
  EXPECT_EQ(sum.xi_final, r.xi_at(r.size() - 1).norm());
  std::size_t settle = 0;
  double max_tilt = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (tilt_angle(r.state(i).R) >= s.criteria.settle_tilt) settle = i + 1;
    max_tilt = std::max(max_tilt, tilt_angle(r.state(i).R));
  }
  ASSERT_LT(settle, r.size());
  EXPECT_EQ(sum.settle_time, r.t[settle]);
  EXPECT_EQ(sum.max_tilt, max_tilt);
  EXPECT_EQ(sum.outcome, Outcome::Upright);
  EXPECT_GE(sum.b_hat_final, s.gains.b_lower);
  EXPECT_LE(sum.b_hat_final, s.gains.b_upper);
}

TEST(Batch, AlmostEveryRunEndsUpright) {
  // Theorems 7 and 8 on a small sample (the full study is the command `vcpflight basin`)
  for (ControllerKind kind : {ControllerKind::Pfl, ControllerKind::Adaptive}) {
    RegulationStudy s;
    s.kind = kind;
    s.v_max = 0.2;
    s.omega_max = 3.0;
    s.random_b_hat = true;
    const auto res = BatchRunner(s).run_range(0, 12, 2);
    for (const RunSummary& r : res) {
      EXPECT_EQ(r.outcome, Outcome::Upright)
          << "index " << r.index << ": " << outcome_name(r.outcome) << " tilt0 = " << r.tilt0 << " " << r.message;
      EXPECT_LT(r.settle_time, 15.0);
      EXPECT_LT(r.dist_up_final, 1e-3);
      EXPECT_GT(r.dist_inv_final, 2.8);  // sqrt(8) at least
    }
  }
}

TEST(Batch, StudyBHat0NotGivenIsTheLowerEndOfIbAGivenOneIsUsedAndZeroIsRefused) {
  RegulationStudy s = short_study(ControllerKind::Adaptive, 0.5);
  s.random_b_hat = false;
  EXPECT_FALSE(RegulationStudy().b_hat0.has_value());  // not given by default
  const BatchRunner lower(s);
  const double b_lower = 0.4 * s.plant.b_w;  // Gains::paper's I_b = [0.4 b_w, 4 b_w] (docs/errata.md, C2)
  for (std::int64_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(lower.initial_condition(i).b_hat0, b_lower);
  EXPECT_DOUBLE_EQ(lower.make_initial_condition(Mat3::Identity()).b_hat0, b_lower);
  // the lower end given explicitly: the same runs, bit for bit
  RegulationStudy given_lower = s;
  given_lower.b_hat0 = s.gains.b_lower;
  const auto a = lower.run_range(0, 3, 1), b = BatchRunner(given_lower).run_range(0, 3, 1);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_DOUBLE_EQ(a[k].b_hat0, b_lower);
    expect_identical(a[k], b[k]);
  }
  // a value in I_b is used by every sample and run; make_initial_condition's own argument wins
  const double mid = 5e-4;
  ASSERT_GT(mid, s.gains.b_lower);
  ASSERT_LT(mid, s.gains.b_upper);
  s.b_hat0 = mid;
  const BatchRunner fixed(s);
  for (std::int64_t i = 0; i < 4; ++i) EXPECT_EQ(fixed.initial_condition(i).b_hat0, mid);
  EXPECT_EQ(fixed.make_initial_condition(Mat3::Identity()).b_hat0, mid);
  EXPECT_EQ(fixed.make_initial_condition(Mat3::Identity(), Vec3::Zero(), Vec3::Zero(), 3e-4).b_hat0, 3e-4);
  for (const RunSummary& r : fixed.run_range(0, 2, 1)) EXPECT_EQ(r.b_hat0, mid);
  // an explicit 0 (the old "not given") is refused, for any controller kind, naming the field
  for (ControllerKind kind : {ControllerKind::Adaptive, ControllerKind::Pfl})
    for (double bad : {0.0, -1e-4, std::nan("")}) {
      RegulationStudy z = short_study(kind, 0.5);
      z.b_hat0 = bad;
      try {
        BatchRunner{z};
        ADD_FAILURE() << "b_hat0 = " << bad << " was accepted";
      } catch (const InvalidArgument& e) {
        EXPECT_EQ(std::string(e.what()), "study.b_hat0 must be finite and > 0 when given, got " + format_double(bad) +
                                             "; leave it not given (None in Python, std::nullopt in C++) for the "
                                             "lower end of I_b");
      }
    }
  // PFL knows b_w: a given b_hat0 outside I_b is accepted there, and b_w is what the runs use
  RegulationStudy pfl = short_study(ControllerKind::Pfl, 0.5);
  pfl.b_hat0 = 10 * pfl.gains.b_upper;
  EXPECT_EQ(BatchRunner(pfl).initial_condition(0).b_hat0, pfl.plant.b_w);
}

TEST(Batch, ValidationNamesTheArgumentTheValueAndTheRule) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  RegulationStudy s;
  s.v_max = -1.0;
  EXPECT_EQ(message([&] { BatchRunner{s}; }), "study.v_max must be finite and >= 0, got -1");
  s = RegulationStudy();
  s.b_hat0 = 1e-3;
  EXPECT_NE(message([&] { BatchRunner{s}; }).find("study.b_hat0 must lie in I_b"), std::string::npos);
  s = RegulationStudy();
  s.criteria.inverted_tilt = 1.0;
  EXPECT_EQ(message([&] { BatchRunner{s}; }), "criteria.inverted_tilt must be finite and in (pi/2, pi) [rad], got 1");
  s = RegulationStudy();
  s.options.output_dt = 0.0;
  EXPECT_EQ(message([&] { BatchRunner{s}; }), "options.output_dt must be finite and > 0, got 0");
  const BatchRunner runner{RegulationStudy()};
  EXPECT_EQ(message([&] { runner.run_range(-1, 2); }), "start must be >= 0, got -1");
  EXPECT_EQ(message([&] { runner.run_range(0, 2, -3); }), "threads must be >= 0 (0: the hardware concurrency), got -3");
  EXPECT_EQ(message([&] { runner.run_indices({0, -5}); }), "indices must be >= 0, got -5 at position 1");
  EXPECT_EQ(message([&] { runner.initial_condition(-2); }), "index must be >= 0, got -2");
  InitialCondition bad = runner.make_initial_condition(Mat3::Identity());
  bad.b_hat0 = 1.0;
  EXPECT_NE(message([&] { runner.run_initial_conditions({bad}); }).find("initial_conditions[0].b_hat0 must lie in I_b"),
            std::string::npos);
  bad = runner.make_initial_condition(Mat3::Identity());
  bad.x0.R(0, 0) = 2.0;
  EXPECT_NE(
      message([&] { runner.run_initial_conditions({bad}); }).find("initial_conditions[0].x0.R must be a rotation"),
      std::string::npos);
  EXPECT_EQ(BatchRunner::resolve_threads(3), 3);
  EXPECT_GE(BatchRunner::resolve_threads(0), 1);
  EXPECT_STREQ(outcome_name(Outcome::NotSettled), "NOT_SETTLED");
}
