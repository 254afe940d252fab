// The baseline controllers of baselines.hpp: the geometric tracking controller on SE(3) of
// Lee, Leok and McClamroch (2010) and the RoboBee cascade of Ma et al. (2013). Each is checked
// at its equilibrium (hover thrust, zero torque), by the eigenvalues of the numerical
// linearisation of its closed loop with the RoboBee plant, by tracking a slow reference on the
// averaged plant (1)-(6), and by a property from its paper.
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "test_util.hpp"

namespace vcpflight {
namespace {

// The closed loop in the minimal coordinates s = (r, theta, v, omega) about hover at r_h,
// R = exp(hat(theta)) (theta a rotation vector; d theta/dt = omega to first order at theta = 0,
// omega = 0), and its Jacobian by central differences.
template <class C>
Eigen::Matrix<double, 12, 12> closed_loop_jacobian(const C& c, const VehicleParams& plant, const Vec3& r_h) {
  const auto f = [&](const Eigen::Matrix<double, 12, 1>& s) {
    State x;
    x.r = r_h + s.segment<3>(0);
    x.R = exp_so3(s.segment<3>(3));
    x.v = s.segment<3>(6);
    x.omega = s.segment<3>(9);
    const StateDerivative d = plant_derivative(plant, x, c.control(0.0, x, Reference()).u);
    Eigen::Matrix<double, 12, 1> out;
    out << d.r_dot, x.omega, d.v_dot, d.omega_dot;
    return out;
  };
  Eigen::Matrix<double, 12, 12> J;
  const double h = 1e-6;
  for (int i = 0; i < 12; ++i) {
    Eigen::Matrix<double, 12, 1> e = Eigen::Matrix<double, 12, 1>::Zero();
    e(i) = h;
    J.col(i) = (f(e) - f(-e)) / (2.0 * h);
  }
  return J;
}

TEST(Baselines, DoubleIntegratorLqrGainsMatchTheRiccatiSolver) {
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  const Eigen::Vector2d B(0, 1);
  const Eigen::Matrix2d Q = Eigen::Vector2d(100.0, 10.0).asDiagonal();
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(0.01);
  const CareResult care = solve_care(A, B, Q, R);
  const DoubleIntegratorGains g = double_integrator_lqr(100.0, 10.0, 0.01);
  EXPECT_NEAR(g.k_p, care.K(0, 0), 1e-9 * g.k_p);
  EXPECT_NEAR(g.k_v, care.K(0, 1), 1e-9 * g.k_v);
  EXPECT_NEAR(g.k_p, 100.0, 1e-12);
  EXPECT_NEAR(g.k_v, std::sqrt(1200.0), 1e-12);
}

TEST(Baselines, LeeEq9AttitudeErrorFunctionIsOneMinusTheCosineOfTheRelativeAngle) {
  for (int i = 0; i < 20; ++i) {
    const Mat3 Rd = testing::random_rotation();
    const double angle = testing::uniform(0.0, M_PI);
    const Vec3 axis = testing::uniform3(-1.0, 1.0);
    const Mat3 R = Rd * axis_angle(axis, angle);
    EXPECT_NEAR(attitude_error_function(R, Rd), 1.0 - std::cos(angle), 1e-12);
  }
  EXPECT_NEAR(attitude_error_function(axis_angle(Vec3::UnitX(), M_PI), Mat3::Identity()), 2.0, 1e-15);
}

TEST(Baselines, LeeEq10AttitudeErrorIsTheDerivativeOfPsi) {
  for (int i = 0; i < 20; ++i) {
    const Mat3 R = testing::random_rotation(), Rd = testing::random_rotation();
    const Vec3 eta = testing::uniform3(-1.0, 1.0);
    const double h = 1e-6;
    const double dpsi =
        (attitude_error_function(R * exp_so3(h * eta), Rd) - attitude_error_function(R * exp_so3(-h * eta), Rd)) /
        (2.0 * h);
    EXPECT_NEAR(attitude_error(R, Rd).dot(eta), dpsi, 1e-8);
  }
}

TEST(Baselines, GeometricGainsKeepLeeEtAlsRatiosOnTheRoboBee) {
  const VehicleParams p = VehicleParams::robobee();
  const GeometricGains g = GeometricGains::robobee(p);
  EXPECT_NEAR(g.k_x, 100.0, 1e-12);
  EXPECT_NEAR(std::sqrt(g.k_R / p.I_xx) / std::sqrt(g.k_x), std::sqrt(8.81 / 0.082) / 4.0, 1e-12);
  EXPECT_NEAR(g.k_Omega / (2.0 * std::sqrt(g.k_R * p.I_xx)), 2.54 / (2.0 * std::sqrt(8.81 * 0.082)), 1e-12);
  EXPECT_NEAR(g.com_offset, 0.036, 1e-15);
}

TEST(Baselines, DefaultConstructedGainsAreBitIdenticalToTheRoboBeeDesignAndValid) {
  // the member initialisers are robobee()'s values written out: equal in every bit (==, exact)
  EXPECT_TRUE(GeometricGains{} == GeometricGains::robobee());
  EXPECT_TRUE(CascadeGains{} == CascadeGains::robobee());
  EXPECT_NO_THROW(GeometricGains{}.validate());
  EXPECT_NO_THROW(CascadeGains{}.validate());
  EXPECT_NO_THROW(GeometricController(VehicleParams::robobee(), GeometricGains{}));
  EXPECT_NO_THROW(CascadeController(VehicleParams::robobee(), CascadeGains{}));
}

TEST(Baselines, RoboBeeGainsStillScaleWithTheVehicle) {
  // robobee(p) is still computed from p, not the defaults: another inertia and arm length
  // change the attitude gains and the CoM offset, and leave the translational gains
  const VehicleParams p = VehicleParams::fuller2014();
  const GeometricGains g = GeometricGains::robobee(p), d{};
  EXPECT_FALSE(g == d);
  EXPECT_EQ(g.k_x, d.k_x);
  EXPECT_EQ(g.k_v, d.k_v);
  EXPECT_NE(g.k_R, d.k_R);
  EXPECT_NE(g.k_Omega, d.k_Omega);
  EXPECT_NEAR(g.k_R / d.k_R, p.I_xx / VehicleParams::robobee().I_xx, 1e-12);
  EXPECT_DOUBLE_EQ(g.com_offset, 4.0 * p.l);
  const CascadeGains c = CascadeGains::robobee(p);
  EXPECT_FALSE(c == CascadeGains{});
  EXPECT_EQ(c.k_att, g.k_R);
  EXPECT_EQ(c.k_att_rate, g.k_Omega);
  EXPECT_EQ(c.com_offset, g.com_offset);
}

template <class C>
void expect_hover_input(const C& c, const VehicleParams& p) {
  Reference ref;
  ref.phi = Vec3(0.1, -0.2, 0.3);
  State x;
  x.r = ref.phi - 4.0 * p.l * Vec3::UnitZ();
  const Input u = c.input(x, ref);
  EXPECT_NEAR(u(0), p.g, 1e-12);
  EXPECT_LT(u.tail<3>().norm(), 1e-20);
}

TEST(Baselines, GeometricAtHoverGivesHoverThrustAndZeroTorque) {
  expect_hover_input(GeometricController(), VehicleParams::robobee());
}

TEST(Baselines, CascadeAtHoverGivesHoverThrustAndZeroTorque) {
  expect_hover_input(CascadeController(), VehicleParams::robobee());
}

TEST(Baselines, GeometricLinearisationAtHoverIsHurwitz) {
  const VehicleParams p = VehicleParams::robobee();
  const Vec3 r_h(0, 0, -0.036);
  const auto ev = closed_loop_jacobian(GeometricController(p), p, r_h).eigenvalues();
  for (int i = 0; i < 12; ++i) EXPECT_LT(ev(i).real(), -1.0) << ev(i);
}

TEST(Baselines, CascadeLinearisationAtHoverIsHurwitzExceptTheUnregulatedYaw) {
  const VehicleParams p = VehicleParams::robobee();
  const auto J = closed_loop_jacobian(CascadeController(p), p, Vec3(0, 0, -0.036));
  const Eigen::EigenSolver<Eigen::Matrix<double, 12, 12>> es(J);
  int zeros = 0;
  for (int i = 0; i < 12; ++i) {
    const auto l = es.eigenvalues()(i);
    if (std::abs(l) < 1e-6) {
      ++zeros;
      const Eigen::Matrix<double, 12, 1> v = es.eigenvectors().col(i).real().normalized();
      EXPECT_NEAR(std::abs(v(5)), 1.0, 1e-6);  // the yaw angle theta_3
    } else {
      EXPECT_LT(l.real(), -0.5) << l;  // the slowest: the yaw rate, -k_yaw_rate / I_zz = -1 / s
    }
  }
  EXPECT_EQ(zeros, 1);
}

TEST(Baselines, GeometricDragFeedforwardCancelsTheModelsDragForceAndTorque) {
  const VehicleParams p = VehicleParams::robobee();
  GeometricGains off = GeometricGains::robobee(p);
  off.drag_feedforward = false;
  const GeometricController with(p), without(p, off);
  for (int i = 0; i < 10; ++i) {
    const State x = testing::random_state();
    const Reference ref = testing::random_reference();
    const Input du = with.input(x, ref) - without.input(x, ref);
    // thrust: the drag force per unit mass taken off the desired force, projected on b3
    EXPECT_NEAR(du(0), -drag_force(p, x).dot(x.R.col(2)) / p.m, 1e-9 * (1.0 + std::abs(du(0))));
    // torque: -tau_aero, plus the change of -k_R e_R through R_d (which sees the new force)
    const Vec3 expected =
        -drag_torque(p, x) - with.gains().k_R * (attitude_error(x.R, with.desired_attitude(x, ref)) -
                                                 attitude_error(x.R, without.desired_attitude(x, ref)));
    EXPECT_LT((du.tail<3>() - expected).norm(), 1e-12 * (1e-6 + expected.norm()));
    EXPECT_GT(drag_torque(p, x).norm(), 1e-9);  // the term tested is not negligible
  }
}

template <class C>
SimulationResult slow_lissajous_run(const C& c) {
  const Lissajous slow = Lissajous::paper(0.05, 2.0, 3.0, 10.0);
  SimulationOptions o;
  o.t_final = 10.0;
  o.output_dt = 0.01;
  o.rtol = 1e-8;
  State x0;
  x0.r = slow.at(0.0).phi - Vec3(0, 0, 0.036);
  x0.v = slow.at(0.0).phi_dot;
  return Simulator(VehicleParams::robobee(), PluginController(c), slow, o).run(x0, 0.0);
}

// The largest CoM error after the first 2 s [m].
double late_com_error(const SimulationResult& r) {
  double e = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r.t[i] >= 2.0) e = std::max(e, (r.state(i).r - (r.reference(i).phi - Vec3(0, 0, 0.036))).norm());
  return e;
}

// A Lissajous of 50 mm amplitude and a 10 s period (accelerations up to 0.18 m/s^2). The lag
// left is that of R_d's rate (Omega_d = 0): 0.59 mm on this build.
TEST(Baselines, GeometricTracksASlowLissajousOnTheAveragedPlant) {
  const SimulationResult r = slow_lissajous_run(GeometricController());
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LT(late_com_error(r), 1e-3);
}

TEST(Baselines, CascadeWithTheDragModelTracksASlowLissajousOnTheAveragedPlant) {
  CascadeGains g = CascadeGains::robobee();
  g.drag_feedforward = true;
  const SimulationResult r = slow_lissajous_run(CascadeController(VehicleParams::robobee(), g));
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LT(late_com_error(r), 1e-3);
}

// Without a drag model (as flown) the drag torque (6) at 9 cm/s, l b_w |v| ~ 1.6e-7 N m, is
// ~1/6 of the attitude gain per radian: the cascade follows the curve with an error of ~18 mm.
TEST(Baselines, CascadeWithoutTheDragModelFollowsASlowLissajousWithADragLag) {
  const SimulationResult r = slow_lissajous_run(CascadeController());
  ASSERT_TRUE(r.success) << r.message;
  const double e = late_com_error(r);
  EXPECT_GT(e, 5e-3);
  EXPECT_LT(e, 25e-3);
}

// Lee et al.'s Proposition 1 (attitude-controlled flight): with R_d fixed, Psi decays
// exponentially from any Psi(0) < 2 at rest. R_d is held at the identity by position gains
// near zero on a plant without drag (b_w = 1e-12 N s/m).
TEST(Baselines, LeeProposition1PsiDecaysExponentiallyWithAFixedDesiredAttitude) {
  VehicleParams p = VehicleParams::robobee();
  p.b_w = 1e-12;
  GeometricGains g = GeometricGains::robobee(p);
  g.k_x = g.k_v = 1e-12;
  const GeometricController c(p, g);
  for (double tilt_deg : {30.0, 85.0, 150.0}) {
    State x0;
    x0.R = axis_angle(Vec3(1, 1, 0), tilt_deg * M_PI / 180.0);
    SimulationOptions o;
    o.t_final = 1.0;
    o.output_dt = 0.02;
    const SimulationResult r = Simulator(p, PluginController(c), SetPoint(), o).run(x0, 0.0);
    ASSERT_TRUE(r.success) << r.message;
    const double psi0 = attitude_error_function(r.state(0).R, Mat3::Identity());
    EXPECT_NEAR(psi0, 1.0 - std::cos(tilt_deg * M_PI / 180.0), 1e-12);
    double prev = psi0;
    for (std::size_t i = 1; i < r.size(); ++i) {
      EXPECT_LT((c.desired_attitude(r.state(i), r.reference(i)) - Mat3::Identity()).norm(), 1e-6);  // ~1e-9: k_x e_x
      const double psi = attitude_error_function(r.state(i).R, Mat3::Identity());
      // slowest attitude pole ~9.9 / s and Psi ~ angle^2, but from rest the angle starts slowly:
      // the envelope 2 psi0 exp(-6 t) (measured: at most 1.57 psi0 exp(-6 t), from 150 deg)
      EXPECT_LE(psi, 2.0 * psi0 * std::exp(-6.0 * r.t[i])) << tilt_deg << " deg at t = " << r.t[i];
      EXPECT_LT(psi, prev);
      prev = psi;
    }
    EXPECT_LT(prev, 1e-6 * psi0);
  }
}

TEST(Baselines, BadGainsAreRefusedNamingTheGain) {
  GeometricGains g = GeometricGains::robobee();
  g.k_R = -1.0;
  try {
    GeometricController c(VehicleParams::robobee(), g);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "gains.k_R must be finite and > 0, got -1");
  }
  CascadeGains cg = CascadeGains::robobee();
  cg.max_tilt = 2.0;
  EXPECT_THROW(CascadeController(VehicleParams::robobee(), cg), InvalidArgument);
  State x;
  x.r(0) = NAN;
  EXPECT_THROW(GeometricController().input(x), InvalidArgument);
}

}  // namespace
}  // namespace vcpflight
