// The CLF-QP variant of (33) (constrained.hpp): the closed-form box and half-space QP against an
// independent active-set enumeration, and the controller's properties: it never leaves the box,
// equals (33) bit for bit when the bounds are inactive, keeps V_dot <= -c V (V_dot from the plant
// model's eta_dot, not from the controller's own formula) whenever some box point does, equals
// clipping whenever clipping keeps it, and tracks the shaped reference in closed loop.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "test_util.hpp"

namespace vcpflight {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// This file's own random stream: drawing from the suite's shared rng() would shift the
// samples every later test sees (a Riccati test's random problems among them).
std::mt19937_64& gen() {
  static std::mt19937_64 g(20261217);
  return g;
}
double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen()); }
Vec3 uniform3(double lo, double hi) { return Vec3(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)); }
Mat3 random_rotation() {
  std::normal_distribution<double> n(0.0, 1.0);
  const Vec4 q(n(gen()), n(gen()), n(gen()), n(gen()));
  return quat_to_rot(q.normalized());
}
State random_state() {  // the magnitudes of random_state
  State x;
  x.r = uniform3(-1.0, 1.0);
  x.R = random_rotation();
  x.v = uniform3(-2.0, 2.0);
  x.omega = uniform3(-20.0, 20.0);
  return x;
}
Reference random_reference() {  // the magnitudes of random_reference
  Reference ref;
  ref.phi = uniform3(-0.5, 0.5);
  ref.phi_dot = uniform3(-1.0, 1.0);
  ref.phi_ddot = uniform3(-30.0, 30.0);
  return ref;
}

// The QP by enumeration of every active set: each channel at its lower bound, free or at its
// upper bound (3^4), the half-space active or not; the equality-constrained QP of each set in
// closed form; the feasible candidate of least objective. Independent of the kink walk.
struct Brute {
  Input u;
  double objective = kInf;
};
Brute brute_force(const Input& u0, const Input& w, const Input& a, double beta, const Input& lo, const Input& hi) {
  Brute best;
  const double tol = 1e-9;
  const auto objective = [&](const Input& u) { return 0.5 * (u - u0).cwiseProduct(w).dot(u - u0); };
  const auto feasible = [&](const Input& u) {
    const Input scale = (hi - lo).cwiseMin(Input::Constant(1e300)).cwiseMax(Input::Constant(1e-300));
    for (int i = 0; i < 4; ++i)
      if (!(u(i) >= lo(i) - tol * scale(i) && u(i) <= hi(i) + tol * scale(i))) return false;
    const double s = a.cwiseAbs().dot(u.cwiseAbs()) + std::abs(beta);
    return a.dot(u) <= beta + tol * s;
  };
  for (int pattern = 0; pattern < 81; ++pattern) {
    int code = pattern;
    Input u = u0;
    bool free[4];
    bool skip = false;
    for (int i = 0; i < 4; ++i) {
      const int c = code % 3;
      code /= 3;
      free[i] = c == 1;
      if (c == 0) u(i) = lo(i);
      if (c == 2) u(i) = hi(i);
      if (!free[i] && !std::isfinite(u(i))) skip = true;
    }
    if (skip) continue;
    if (feasible(u) && objective(u) < best.objective) best = {u, objective(u)};  // half-space inactive
    // half-space active: sum_F a_i u_i = beta - sum_fixed a_i u_i
    double rhs = beta, denom = 0.0, at_u0 = 0.0;
    for (int i = 0; i < 4; ++i) {
      if (free[i]) {
        denom += a(i) * a(i) / w(i);
        at_u0 += a(i) * u0(i);
      } else {
        rhs -= a(i) * u(i);
      }
    }
    if (!(denom > 0.0)) continue;
    const double mu = (at_u0 - rhs) / denom;
    Input v = u;
    for (int i = 0; i < 4; ++i)
      if (free[i]) v(i) = u0(i) - mu * a(i) / w(i);
    if (feasible(v) && objective(v) < best.objective) best = {v, objective(v)};
  }
  return best;
}

Input random_box_lo(Input* hi) {
  Input lo;
  lo << uniform(-5.0, 20.0), uniform(-3e-6, 0.0), uniform(-3e-6, 0.0), uniform(-3e-6, 0.0);
  *hi = lo + Input(uniform(1.0, 40.0), uniform(1e-7, 4e-6), uniform(1e-7, 4e-6), uniform(1e-7, 4e-6));
  return lo;
}

TEST(ClfQp, BoxHalfspaceClosedFormEqualsTheActiveSetEnumeration) {
  int active = 0, infeasible = 0;
  for (int k = 0; k < 3000; ++k) {
    Input hi;
    const Input lo = random_box_lo(&hi);
    Input u0;
    u0 << uniform(-20.0, 60.0), uniform3(-6e-6, 6e-6);
    const Input w(1.0 / 400.0, 1.0 / 4e-12, 1.0 / 4e-12, 1.0 / 4e-12);
    Input a;
    a << uniform(-1.0, 1.0), uniform3(-1e7, 1e7);
    if (k % 7 == 0) a(3) = 0.0;  // as in the controller: tau_3 does not enter V_dot
    // beta around a^T clip(u0) so that all three cases occur
    const Input uc = u0.cwiseMax(lo).cwiseMin(hi);
    const double spread = a.cwiseAbs().dot(hi - lo);
    const double beta = a.dot(uc) + uniform(-0.8, 0.2) * spread;
    const BoxQpSolution s = solve_box_halfspace_qp(u0, w, a, beta, lo, hi);
    EXPECT_TRUE(((s.u.array() >= lo.array()) && (s.u.array() <= hi.array())).all())
        << "u = " << s.u.transpose() << ", lambda = " << s.lambda << ", feasible = " << s.feasible;
    const Brute b = brute_force(u0, w, a, beta, lo, hi);
    if (!s.feasible) {
      ++infeasible;
      EXPECT_EQ(b.objective, kInf) << "the enumeration found a feasible point: " << b.u.transpose();
      // the face minimising a^T u
      for (int i = 0; i < 4; ++i)
        if (a(i) != 0.0) {
          EXPECT_EQ(s.u(i), a(i) > 0.0 ? lo(i) : hi(i));
        }
      continue;
    }
    if (s.lambda > 0.0) ++active;
    ASSERT_LT(b.objective, kInf);
    const Input scale = hi - lo;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.u(i), b.u(i), 1e-9 * scale(i)) << "k = " << k << " channel " << i;
  }
  EXPECT_GT(active, 300);  // the three cases were all exercised
  EXPECT_GT(infeasible, 100);
}

TEST(ClfQp, BoxHalfspaceWithUnboundedChannelsSolvesPastTheLastKink) {
  // T bounded below only, torques unbounded: the tail slope decides
  const Input lo(0.0, -kInf, -kInf, -kInf), hi(kInf, kInf, kInf, kInf);
  const Input u0(5.0, 1.0, -2.0, 0.0), w(1.0, 2.0, 0.5, 1.0), a(1.0, 1.0, -1.0, 0.0);
  const double beta = -10.0;  // a^T u0 = 8
  const BoxQpSolution s = solve_box_halfspace_qp(u0, w, a, beta, lo, hi);
  // by hand: s = W^-1 a = (1, 0.5, -2, 0), u(lambda) = (max(5 - lambda, 0), 1 - lambda / 2, -2 + 2 lambda, 0),
  // g(lambda) = max(5 - lambda, 0) + 3 - 2.5 lambda: g(5) = -9.5 > beta (the only kink, T at 0),
  // then g = 3 - 2.5 lambda = -10 at lambda = 5.2
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.lambda, 5.2, 1e-12);
  EXPECT_NEAR(s.u(0), 0.0, 0.0);
  EXPECT_NEAR(s.u(1), 1.0 - 5.2 / 2.0, 1e-12);
  EXPECT_NEAR(s.u(2), -2.0 + 2.0 * 5.2, 1e-12);
  EXPECT_NEAR(a.dot(s.u), beta, 1e-12);
}

TEST(ClfQp, BoxHalfspaceRejectsInvalidArgumentsByName) {
  const Input z = Input::Zero(), one = Input::Ones();
  EXPECT_THROW(solve_box_halfspace_qp(z, z, one, 0.0, -one, one), InvalidArgument);  // w = 0
  try {
    solve_box_halfspace_qp(z, one, one, 0.0, one, -one);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("lo and hi must satisfy lo <= hi"), std::string::npos) << e.what();
  }
  EXPECT_THROW(solve_box_halfspace_qp(z, one, one, std::nan(""), -one, one), InvalidArgument);
}

VcpController paper_vcp(double k_c = 3.0) { return VcpController(VehicleParams::robobee(), Gains::paper(k_c)); }

InputLimits finite_authors_limits() {
  InputLimits l = InputLimits::authors_code();
  l.yaw_torque_max = 2e-6;
  return l;
}

// V_dot of the model the controller uses, from the plant model's eta_dot (12), independent of
// the controller's a and V_dot(u33).
double model_V_dot(const VcpController& c, const State& x, const Reference& ref, const Input& u, double b) {
  const Vec6 xi = c.xi(x, ref);
  Vec6 xi_dot = c.transform().eta_dot(x, u, b);
  xi_dot.head<3>() -= ref.phi_dot;
  xi_dot.tail<3>() -= ref.phi_ddot;
  return 2.0 * xi.dot(c.P() * xi_dot);
}

// min over the box of V_dot: V_dot is affine in u, so at a vertex (tau_3 does not enter).
double min_box_V_dot(const VcpController& c, const State& x, const Reference& ref, double b, const Input& lo,
                     const Input& hi) {
  double best = kInf;
  for (int v = 0; v < 8; ++v) {
    const Input u((v & 1) ? hi(0) : lo(0), (v & 2) ? hi(1) : lo(1), (v & 4) ? hi(2) : lo(2), 0.0);
    best = std::min(best, model_V_dot(c, x, ref, u, b));
  }
  return best;
}

// States near hover with errors of a few cm, so that some steps saturate and some do not.
State near_hover_state() {
  State x;
  x.r = uniform3(-0.05, 0.05);
  x.R = exp_so3(uniform3(-0.6, 0.6));
  x.v = uniform3(-0.3, 0.3);
  x.omega = uniform3(-5.0, 5.0);
  return x;
}
Reference near_reference() {
  Reference ref;
  ref.phi = Vec3(0.0, 0.0, 0.036) + uniform3(-0.05, 0.05);
  ref.phi_dot = uniform3(-0.3, 0.3);
  ref.phi_ddot = uniform3(-5.0, 5.0);
  return ref;
}

TEST(ClfQp, NeverLeavesTheBoxAndKeepsTheLyapunovDecreaseWhereverTheBoxAllowsIt) {
  const VcpController vcp = paper_vcp();
  for (const bool adaptive : {true, false}) {
    ClfQpOptions o;
    o.adaptive = adaptive;
    const ClfQpController qp(vcp, finite_authors_limits(), o);
    int saturated = 0, kept = 0, impossible = 0, clipping_broke = 0;
    for (int k = 0; k < 2000; ++k) {
      const State x = k % 2 ? near_hover_state() : random_state();
      const Reference ref = k % 2 ? near_reference() : random_reference();
      const double b = adaptive ? uniform(0.8e-4, 8e-4) : vcp.params().b_w;
      const ClfQpStep st = qp.step(x, ref, b);
      ASSERT_TRUE(((st.u.array() >= qp.lower().array()) && (st.u.array() <= qp.upper().array())).all())
          << st.u.transpose();
      const bool in_box = ((st.u33.array() >= qp.lower().array()) && (st.u33.array() <= qp.upper().array())).all();
      if (!in_box) ++saturated;
      const Vec6 xi = vcp.xi(x, ref);
      const double V = xi.dot(vcp.P() * xi);  // the CLF of the QP (not (23), which adds k_p and omega terms)
      EXPECT_NEAR(st.V, V, 1e-12 * V);
      const double c = qp.decay_rate();
      const double vd = model_V_dot(vcp, x, ref, st.u, b);
      const double scale = std::abs(c * V) + std::abs(st.V_dot33) + 1e-300;
      EXPECT_NEAR(vd, st.V_dot, 1e-7 * scale);  // the controller's affine V_dot is the model's
      if (min_box_V_dot(vcp, x, ref, b, qp.lower(), qp.upper()) <= -c * V - 1e-9 * scale) {
        EXPECT_TRUE(st.feasible);
        EXPECT_LE(vd, -c * V + 1e-7 * scale) << "k = " << k;
        ++kept;
        const Input clipped = st.u33.cwiseMax(qp.lower()).cwiseMin(qp.upper());
        if (model_V_dot(vcp, x, ref, clipped, b) > -c * V + 1e-6 * scale) {
          ++clipping_broke;
        } else {
          EXPECT_TRUE(((st.u - clipped).cwiseAbs().array() <= 1e-12 * (qp.upper() - qp.lower()).array()).all());
        }
      } else if (min_box_V_dot(vcp, x, ref, b, qp.lower(), qp.upper()) > -c * V + 1e-9 * scale) {
        EXPECT_FALSE(st.feasible);
        EXPECT_NEAR(vd, min_box_V_dot(vcp, x, ref, b, qp.lower(), qp.upper()),
                    1e-7 * scale);  // the best the box allows
        ++impossible;
      }
      if (adaptive) {
        EXPECT_EQ(st.b_hat_dot, vcp.tracking(x, b, ref).b_hat_dot);
      }
    }
    EXPECT_GT(saturated, 500);
    EXPECT_GT(kept, 200);
    EXPECT_GT(impossible, 50);
    EXPECT_GT(clipping_broke, 20);  // cases where the QP differs from clipping
  }
}

TEST(ClfQp, EqualsThePaperLaw33BitForBitWhenTheBoundsAreInactive) {
  const VcpController vcp = paper_vcp();
  const ClfQpController unbounded(vcp, InputLimits());
  ClfQpOptions known;
  known.adaptive = false;
  const ClfQpController unbounded_known(vcp, InputLimits(), known);
  InputLimits wide;
  wide.thrust_min = -1e6;
  wide.thrust_max = 1e6;
  wide.torque_max = 1.0;
  wide.yaw_torque_max = 1.0;
  const ClfQpController big_box(vcp, wide);
  for (int k = 0; k < 500; ++k) {
    const State x = random_state();
    const Reference ref = random_reference();
    const double b = uniform(0.8e-4, 8e-4);
    const AdaptiveOutput o = vcp.tracking(x, b, ref);
    for (const ClfQpController* c : {&unbounded, &big_box}) {
      const ControlOutput out = c->control(0.0, x, ref, b);
      for (int i = 0; i < 4; ++i) EXPECT_EQ(out.u(i), o.u(i));
      EXPECT_EQ(out.z_dot, o.b_hat_dot);
      EXPECT_EQ(c->step(x, ref, b).lambda, 0.0);
    }
    const ControlOutput k_out = unbounded_known.control(0.0, x, ref, b);
    const Input u15 = vcp.pfl(x, ref);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(k_out.u(i), u15(i));
    EXPECT_EQ(k_out.z_dot, 0.0);
  }
}

TEST(ClfQp, MaxDecayRateIsTheDecayOf33AndBoundsTheTextbookRatio) {
  for (const double k_c : {0.0, 3.0}) {
    const VcpController vcp = paper_vcp(k_c);
    const ClfQpController qp(vcp, InputLimits::authors_code());
    const Mat6 N = vcp.gains().Q_c + vcp.K().transpose() * vcp.gains().R_c * vcp.K();
    const double lmin = Eigen::SelfAdjointEigenSolver<Mat6>(N).eigenvalues()(0);
    const double pmax = Eigen::SelfAdjointEigenSolver<Mat6>(vcp.P()).eigenvalues()(5);
    EXPECT_GE(qp.max_decay_rate(), 2.0 * k_c + lmin / pmax);
    EXPECT_EQ(qp.decay_rate(), qp.max_decay_rate());
    // (33) attains it: min over xi of -V_dot(u33) / V on random errors, and >= on all
    double ratio_min = kInf;
    for (int k = 0; k < 2000; ++k) {
      const State x = random_state();
      const Reference ref = random_reference();
      const ClfQpStep st = ClfQpController(vcp, InputLimits()).step(x, ref, 2e-4);
      ratio_min = std::min(ratio_min, -st.V_dot33 / st.V);
    }
    EXPECT_GE(ratio_min, qp.max_decay_rate() * (1.0 - 1e-9));
    EXPECT_LT(ratio_min, qp.max_decay_rate() * 1.5);
  }
}

TEST(ClfQp, WeightsDefaultToTheLimitsHalfRanges) {
  const ClfQpController qp(paper_vcp(), InputLimits::authors_code());
  EXPECT_DOUBLE_EQ(qp.weights()(0), 1.0 / 400.0);
  EXPECT_DOUBLE_EQ(qp.weights()(1), 1.0 / 4e-12);
  EXPECT_DOUBLE_EQ(qp.weights()(2), 1.0 / 4e-12);
  const VehicleParams p = VehicleParams::robobee();
  EXPECT_DOUBLE_EQ(qp.weights()(3), 1.0 / std::pow(p.m * p.g * p.l, 2));  // tau_3 unbounded
  EXPECT_DOUBLE_EQ(qp.initial_state(), p.b_w);
}

TEST(ClfQp, InitialStateIsTheModelsDragWhenBHat0IsNotGivenElseTheGivenValue) {
  const VcpController vcp = paper_vcp();
  EXPECT_FALSE(ClfQpOptions().b_hat0.has_value());
  EXPECT_EQ(ClfQpController(vcp, InputLimits::authors_code()).initial_state(), vcp.params().b_w);
  ClfQpOptions o;
  o.b_hat0 = vcp.gains().b_lower;
  EXPECT_EQ(ClfQpController(vcp, InputLimits::authors_code(), o).initial_state(), vcp.gains().b_lower);
  // not adaptive: z is unused, b_hat0 is not checked against I_b
  o.adaptive = false;
  o.b_hat0 = 10.0 * vcp.gains().b_upper;
  EXPECT_EQ(ClfQpController(vcp, InputLimits::authors_code(), o).initial_state(), *o.b_hat0);
}

TEST(ClfQp, RejectsOptionsOutsideTheirRulesByName) {
  const VcpController vcp = paper_vcp();
  const auto message = [&](const ClfQpOptions& o, const InputLimits& l = InputLimits::authors_code()) {
    try {
      ClfQpController c(vcp, l, o);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  ClfQpOptions o;
  o.decay_rate = 1e6;
  EXPECT_NE(message(o).find("options.decay_rate must be <= the decay (33) achieves"), std::string::npos) << message(o);
  o = ClfQpOptions();
  o.decay_rate = -1.0;
  EXPECT_NE(message(o).find("options.decay_rate"), std::string::npos);
  o = ClfQpOptions();
  o.weights = Input(1.0, -1.0, 1.0, 1.0);
  EXPECT_NE(message(o).find("options.weights"), std::string::npos);
  o = ClfQpOptions();
  o.b_hat0 = 1e-2;
  EXPECT_NE(message(o).find("options.b_hat0 (not given: the model's b_w) must lie in I_b"), std::string::npos)
      << message(o);
  for (const double bad : {0.0, -1e-4, kInf}) {
    o.b_hat0 = bad;  // an explicit value must be > 0: 0 no longer stands for "the model's b_w"
    EXPECT_NE(message(o).find("options.b_hat0 must be finite and > 0 when given"), std::string::npos) << message(o);
  }
  InputLimits bad;
  bad.torque_max = -1.0;
  EXPECT_NE(message(ClfQpOptions(), bad).find("torque_max"), std::string::npos);
}

TEST(ClfQp, ClosedLoopTracksTheShapedReferenceWithinTheAuthorsLimits) {
  // The paper's scenario slowed to a 4 s period and entered by a 1 s minimum-jerk blend (a
  // reference the feasibility check accepts, docs/conditions.md): the CLF-QP keeps the VCP on it.
  const PaperScenario sc = PaperScenario::make(3.0);
  Lissajous slow = sc.reference;
  slow.period = 4.0;
  const Vec3 start = VcpTransform(sc.plant, sc.gains.alpha).eta(sc.x0).head<3>();
  const double t_final = 4.0;
  const SampledReference shaped = BlendedReference(start, 1.0, slow).sampled(t_final, 1e-3);
  SimulationOptions opts;
  opts.t_final = t_final;
  opts.output_dt = 1e-2;
  opts.limits = InputLimits::authors_code();
  ClfQpOptions o;
  o.b_hat0 = sc.b_hat0;
  const ClfQpController qp(VcpController(sc.plant, sc.gains), opts.limits, o);
  const Simulator sim(sc.plant, PluginController(qp), shaped, opts);
  EXPECT_EQ(sim.controller_name(), "clf_qp");
  const SimulationResult r = sim.run(sc.x0, 0.0);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.b_hat[0], sc.b_hat0);
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_GE(r.input(i)(0), 0.0);
    EXPECT_LE(r.input(i)(0), 40.0);
    EXPECT_LE(std::abs(r.input(i)(1)), 2e-6);
  }
  EXPECT_LT(r.xi_at(r.size() - 1).head<3>().norm(), 5e-3);
  double tilt_max = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) tilt_max = std::max(tilt_max, tilt_angle(r.state(k).R));
  EXPECT_LT(tilt_max, M_PI / 2);
  // b_hat stayed in I_b (projection by a zero rate at the bounds, up to the integration error)
  for (const double b : r.b_hat) {
    EXPECT_GE(b, sc.gains.b_lower * (1.0 - 1e-6));
    EXPECT_LE(b, sc.gains.b_upper * (1.0 + 1e-6));
  }
}

}  // namespace
}  // namespace vcpflight
