// The adaptive cascade (adaptive_cascade.hpp, after Chirarattananon, Ma and Wood 2014) and the
// vector internal state of the plug-in path it needs: its equilibrium, its linearisation with
// the estimates, the Routh conditions of its adaptation, its convergence to hover and to the
// true torque offsets where the 2013 cascade keeps a tilt and a lateral offset, and the
// integration of a user controller's z in R^m (exact in both modes).
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "test_util.hpp"

namespace vcpflight {
namespace {

using Z = AdaptiveCascadeController::Z;

constexpr double kComOffset = 0.036;  // the CoM sits 36 mm below the VCP at hover

// f() throws InvalidArgument with a message containing `part`.
template <class F>
void expect_invalid(F&& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no InvalidArgument (expected one naming: " << part << ")";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(AdaptiveCascade, DefaultConstructedGainsAreBitIdenticalToTheRoboBeeDesignAndValid) {
  EXPECT_TRUE(AdaptiveCascadeGains{} == AdaptiveCascadeGains::robobee());
  EXPECT_NO_THROW(AdaptiveCascadeController(VehicleParams::robobee(), AdaptiveCascadeGains{}));
  // robobee(p) still follows p: gamma_att = 0.2 k_att of p's cascade
  const VehicleParams p = VehicleParams::fuller2014();
  const AdaptiveCascadeGains g = AdaptiveCascadeGains::robobee(p);
  EXPECT_FALSE(g == AdaptiveCascadeGains{});
  EXPECT_TRUE(g.cascade == CascadeGains::robobee(p));
  EXPECT_EQ(g.gamma_att, 0.2 * g.cascade.k_att);
  EXPECT_NE(g.gamma_att, AdaptiveCascadeGains{}.gamma_att);
}

TEST(AdaptiveCascade, AtHoverWithZeroEstimatesGivesHoverThrustZeroTorqueAndZeroRates) {
  const VehicleParams p = VehicleParams::robobee();
  const AdaptiveCascadeController c(p);
  Reference ref;
  ref.phi = Vec3(0.1, -0.2, 0.3);
  State x;
  x.r = ref.phi - kComOffset * Vec3::UnitZ();
  const Input u = c.input(x, ref, Z::Zero());
  EXPECT_NEAR(u(0), p.g, 1e-12);
  EXPECT_LT(u.tail<3>().norm(), 1e-20);
  EXPECT_LT(c.estimate_rate(x, ref, Z::Zero()).norm(), 1e-20);
}

// With estimates z = (d_1, d_2, a_z) the hover input cancels them: the equilibrium of a plant
// with a torque offset d (and a thrust error a_z) is hover with z = the offsets.
TEST(AdaptiveCascade, AtHoverTheInputCancelsTheEstimatedOffsets) {
  const VehicleParams p = VehicleParams::robobee();
  const AdaptiveCascadeController c(p);
  State x;
  x.r = -kComOffset * Vec3::UnitZ();
  const Z z(1.5e-7, -0.8e-7, 0.3);
  const Input u = c.input(x, Reference(), z);
  EXPECT_NEAR(u(0), p.g - 0.3, 1e-12);
  EXPECT_NEAR(u(1), -1.5e-7, 1e-20);
  EXPECT_NEAR(u(2), 0.8e-7, 1e-20);
  EXPECT_EQ(u(3), 0.0);
  EXPECT_LT(c.estimate_rate(x, Reference(), z).norm(), 1e-20);
}

// The closed loop with the plant biased by the estimates' own values, in the minimal
// coordinates (r, theta, v, omega, z - z*) about that equilibrium, by central differences.
Eigen::Matrix<double, 15, 15> closed_loop_jacobian(const AdaptiveCascadeController& c, const VehicleParams& plant,
                                                   const Z& z_star) {
  const auto f = [&](const Eigen::Matrix<double, 15, 1>& s) {
    State x;
    x.r = Vec3(0, 0, -kComOffset) + s.segment<3>(0);
    x.R = exp_so3(s.segment<3>(3));
    x.v = s.segment<3>(6);
    x.omega = s.segment<3>(9);
    const Z z = z_star + s.segment<3>(12);
    Input u;
    Z zd;
    c.control(x, Reference(), z, u, zd);
    const StateDerivative d = plant_derivative(plant, x, u);
    Eigen::Matrix<double, 15, 1> out;
    out << d.r_dot, x.omega, d.v_dot, d.omega_dot, zd;
    return out;
  };
  Eigen::Matrix<double, 15, 15> J;
  for (int i = 0; i < 15; ++i) {
    Eigen::Matrix<double, 15, 1> e = Eigen::Matrix<double, 15, 1>::Zero();
    const double h = i >= 12 && i < 14 ? 1e-13 : 1e-6;  // the torque estimates are ~1e-7 N m
    e(i) = h;
    J.col(i) = (f(e) - f(-e)) / (2.0 * h);
  }
  return J;
}

TEST(AdaptiveCascade, LinearisationWithTheEstimatesIsHurwitzExceptTheUnregulatedYaw) {
  VehicleParams plant = VehicleParams::robobee();
  const Z z_star(1e-7, -0.5e-7, 0.0);
  plant.torque_bias = Vec3(z_star(0), z_star(1), 0.0);
  const AdaptiveCascadeController c(VehicleParams::robobee());
  const Eigen::EigenSolver<Eigen::Matrix<double, 15, 15>> es(closed_loop_jacobian(c, plant, z_star));
  int zeros = 0;
  double slowest = -INFINITY;
  for (int i = 0; i < 15; ++i) {
    const auto l = es.eigenvalues()(i);
    if (std::abs(l) < 1e-6) {
      ++zeros;
      EXPECT_NEAR(std::abs(es.eigenvectors().col(i).real().normalized()(5)), 1.0, 1e-6);  // yaw angle
    } else {
      EXPECT_LT(l.real(), -0.5) << l;
      slowest = std::max(slowest, l.real());
    }
  }
  EXPECT_EQ(zeros, 1);
  EXPECT_LT(slowest, -0.5);
}

// Each attitude axis linearised with b_3d fixed is J s^3 + k_r s^2 + (k + gamma) s + gamma c:
// the constructor refuses gains across the Routh boundary and accepts gains just inside it;
// just outside, the polynomial has a root in the right half plane.
TEST(AdaptiveCascade, RouthConditionsOfTheAdaptationAreEnforcedAtTheirBoundary) {
  const VehicleParams p = VehicleParams::robobee();
  AdaptiveCascadeGains g = AdaptiveCascadeGains::robobee(p);
  const CascadeGains& c = g.cascade;
  const double J = std::max(p.I_xx, p.I_yy);
  // gamma c < k_r (k + gamma) / J  <=>  c < k_r (k + gamma) / (J gamma)
  const double c_max = c.k_att_rate * (c.k_att + g.gamma_att) / (J * g.gamma_att);
  g.c_att = 0.999 * c_max;
  EXPECT_NO_THROW(AdaptiveCascadeController(p, g));
  g.c_att = 1.001 * c_max;
  expect_invalid([&] { AdaptiveCascadeController(p, g); }, "k_att_rate (k_att + gamma_att)");
  Eigen::Matrix3d companion = Eigen::Matrix3d::Zero();
  companion(0, 1) = companion(1, 2) = 1.0;
  companion(2, 0) = -g.gamma_att * g.c_att / J;
  companion(2, 1) = -(c.k_att + g.gamma_att) / J;
  companion(2, 2) = -c.k_att_rate / J;
  const auto roots = companion.eigenvalues();
  EXPECT_GT(roots.real().maxCoeff(), 0.0);

  AdaptiveCascadeGains h = AdaptiveCascadeGains::robobee(p);
  h.c_z = 1.001 * h.cascade.k_vz * (h.cascade.k_z + h.gamma_z) / h.gamma_z;
  expect_invalid([&] { AdaptiveCascadeController(p, h); }, "k_vz (k_z + gamma_z)");
  h = AdaptiveCascadeGains::robobee(p);
  h.gamma_att = 0.0;
  expect_invalid([&] { AdaptiveCascadeController(p, h); }, "gains.gamma_att");
}

template <class C>
SimulationResult hover_run(const C& c, const VehicleParams& plant, double t_final, ControlMode mode) {
  SimulationOptions o;
  o.t_final = t_final;
  o.output_dt = 0.01;
  o.mode = mode;
  State x0;
  x0.r = Vec3(0.01, -0.005, 0.0) - kComOffset * Vec3::UnitZ();
  return Simulator(plant, PluginController(c), SetPoint(), o).run(x0, 0.0);
}

// The torque offsets of a RoboBee, ~1e-7 N m (a tenth of the attitude gain per radian).
VehicleParams biased_plant() {
  VehicleParams p = VehicleParams::robobee();
  p.torque_bias = Vec3(1e-7, -0.7e-7, 0.0);
  return p;
}

// The 2013 cascade against a constant offset d: a steady attitude error |e| = |d| / k_att and,
// through the lateral loop, a CoM offset of g |e| / k_xy per axis (~10 mm for 1e-7 N m).
TEST(AdaptiveCascade, TheNonAdaptiveCascadeKeepsTheSteadyOffsetATorqueBiasPredicts) {
  const VehicleParams plant = biased_plant();
  const CascadeController c;
  const SimulationResult r = hover_run(c, plant, 6.0, ControlMode::Continuous);
  ASSERT_TRUE(r.success) << r.message;
  const Vec3 e = r.state(r.size() - 1).r + kComOffset * Vec3::UnitZ();
  const CascadeGains& g = c.gains();
  // a roll offset (about x) tilts b3 towards -y: the CoM settles on +y... signs by the loop
  EXPECT_NEAR(std::abs(e.y()), plant.g * plant.torque_bias.x() / g.k_att / g.k_xy, 0.05 * 1e-2);
  EXPECT_NEAR(std::abs(e.x()), plant.g * std::abs(plant.torque_bias.y()) / g.k_att / g.k_xy, 0.05 * 1e-2);
  EXPECT_GT(e.head<2>().norm(), 5e-3);
}

TEST(AdaptiveCascade, ConvergesToHoverAndItsEstimatesToTheTrueTorqueBias) {
  const VehicleParams plant = biased_plant();
  const SimulationResult r = hover_run(AdaptiveCascadeController(), plant, 8.0, ControlMode::Continuous);
  ASSERT_TRUE(r.success) << r.message;
  const Vec3 e = r.state(r.size() - 1).r + kComOffset * Vec3::UnitZ();
  EXPECT_LT(e.norm(), 2e-5);
  ASSERT_EQ(r.internal_state(r.size() - 1).size(), 3);
  EXPECT_NEAR(r.internal_state(r.size() - 1)(0), plant.torque_bias.x(), 1e-3 * 1e-7);
  EXPECT_NEAR(r.internal_state(r.size() - 1)(1), plant.torque_bias.y(), 1e-3 * 1e-7);
  EXPECT_NEAR(r.internal_state(r.size() - 1)(2), 0.0, 1e-6);
  EXPECT_EQ(r.b_hat[r.size() - 1], r.internal_state(r.size() - 1)(0));
  EXPECT_LT(r.state(r.size() - 1).R.col(2).cross(Vec3::UnitZ()).norm(), 1e-5);
}

// The vector internal state is integrated in sampled mode too (an Euler step per sample).
TEST(AdaptiveCascade, SampledModeReachesTheSameEstimates) {
  const VehicleParams plant = biased_plant();
  const SimulationResult r = hover_run(AdaptiveCascadeController(), plant, 8.0, ControlMode::Sampled);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_NEAR(r.internal_state(r.size() - 1)(0), plant.torque_bias.x(), 1e-2 * 1e-7);
  EXPECT_NEAR(r.internal_state(r.size() - 1)(1), plant.torque_bias.y(), 1e-2 * 1e-7);
  EXPECT_LT((r.state(r.size() - 1).r + kComOffset * Vec3::UnitZ()).norm(), 1e-4);
}

// A user controller with z in R^2 and z_dot = (1, t) holding the vehicle at hover: z(t) =
// z(0) + (t, t^2 / 2) in continuous mode. In sampled mode z is updated at the samples t_j = j dt
// by an Euler step with the rate held from t_{j-1}, and an output at a sample time shows the
// value held over the interval ending there (as for b_hat and u): with n = k - 1 updates,
// z(t_k) = z(0) + (n dt, dt^2 n (n - 1) / 2) for k >= 1.
class Clock2 : public ControllerBase {
 public:
  int internal_dim() const override { return 2; }
  InternalState initial_state_n() const override { return Eigen::Vector2d(0.5, -1.0); }
  ControlOutputN control_n(double t, const State&, const Reference&, const InternalState&) const override {
    ControlOutputN o;
    o.u << 9.81, 0.0, 0.0, 0.0;
    o.z_dot = Eigen::Vector2d(1.0, t);
    return o;
  }
  std::string name() const override { return "clock2"; }
};

TEST(PluginVectorState, AUserControllersVectorStateIsIntegratedExactlyInBothModes) {
  SimulationOptions o;
  o.t_final = 0.5;
  o.output_dt = 0.1;
  const Simulator cont(VehicleParams::robobee(), ControllerPtr(std::make_shared<Clock2>()), SetPoint(), o);
  EXPECT_EQ(cont.internal_dim(), 2);
  EXPECT_EQ(cont.controller_name(), "clock2");
  const SimulationResult a = cont.run(State(), 0.0);
  ASSERT_TRUE(a.success) << a.message;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a.internal_state(i)(0), 0.5 + a.t[i], 1e-7);  // rtol 1e-8 on z ~ 1
    EXPECT_NEAR(a.internal_state(i)(1), -1.0 + 0.5 * a.t[i] * a.t[i], 1e-7);
    EXPECT_EQ(a.b_hat[i], a.internal_state(i)(0));
  }
  o.mode = ControlMode::Sampled;
  o.sample_rate = 100.0;
  const SimulationResult b =
      Simulator(VehicleParams::robobee(), ControllerPtr(std::make_shared<Clock2>()), SetPoint(), o).run(State(), 0.0);
  ASSERT_TRUE(b.success) << b.message;
  const double dt = 0.01;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double n = std::max(std::round(b.t[i] / dt) - 1.0, 0.0);
    EXPECT_NEAR(b.internal_state(i)(0), 0.5 + n * dt, 1e-12);
    EXPECT_NEAR(b.internal_state(i)(1), -1.0 + dt * dt * n * (n - 1.0) / 2.0, 1e-12);
  }
}

class BadDim : public ControllerBase {
 public:
  explicit BadDim(int m, int m_init = -1) : m_(m), m_init_(m_init < 0 ? m : m_init) {}
  int internal_dim() const override { return m_; }
  InternalState initial_state_n() const override { return InternalState::Zero(m_init_); }
  ControlOutputN control_n(double, const State&, const Reference&, const InternalState&) const override {
    ControlOutputN o;
    o.z_dot = InternalState::Zero(m_);
    return o;
  }

 private:
  int m_, m_init_;
};

TEST(PluginVectorState, BadInternalDimensionsAreRefusedNamingTheRule) {
  const VehicleParams p = VehicleParams::robobee();
  expect_invalid([&] { Simulator(p, ControllerPtr(std::make_shared<BadDim>(0))); },
                 "controller.internal_dim() must lie in [1, 4], got 0");
  expect_invalid([&] { Simulator(p, ControllerPtr(std::make_shared<BadDim>(5))); },
                 "controller.internal_dim() must lie in [1, 4], got 5");
  const Simulator sim(p, ControllerPtr(std::make_shared<BadDim>(3, 2)));
  expect_invalid([&] { sim.run(State(), 0.0); }, "controller.initial_state_n() must have");
  const Simulator two(p, ControllerPtr(std::make_shared<BadDim>(2)));
  expect_invalid([&] { two.rhs(0.0, Simulator::pack(State(), 0.0)); }, "internal_dim() = 2");
}

}  // namespace
}  // namespace vcpflight
