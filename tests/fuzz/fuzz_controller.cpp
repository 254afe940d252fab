// Fuzz target: the controllers (15), (30)-(31), (33) and the Lyapunov function (23).
//
// The controller is one of three fixed ones (the paper's with k_c = 0 and 3, Fuller's vehicle
// with other gains) or is built from fuzzed parameters and gains: construction must accept
// exactly the valid ones (a valid Q_c, R_c always has a stabilising Riccati solution, since
// (A_c + k_c I, B_c) is controllable). Then the checked steps pfl, adaptive, tracking and f4 must
// accept exactly the valid (x, b_hat, ref); what they return is always finite (a non-finite result
// is a DegenerateInput naming the input), and for sane magnitudes their outputs equal
// the unchecked versions, obey the projection of (31), and under pfl the closed loop is linear:
// xi_dot = (A_c - B_c K) xi with xi_dot from the plant (1)-(4) by the chain rule on (9).
#include <array>
#include <optional>

#include "fuzz_common.hpp"
#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::fuzz;

namespace {

const std::array<VcpController, 3>& fixed_controllers() {
  static const std::array<VcpController, 3> c = [] {
    Gains g = Gains::paper(1.0);
    g.alpha = 1.0;
    g.k_w = 1e-9;
    g.Q_c.diagonal() << 10, 20, 30, 1, 2, 3;
    g.R_c(0, 1) = g.R_c(1, 0) = 0.004;
    return std::array<VcpController, 3>{VcpController(VehicleParams::robobee(), Gains::paper(0.0)),
                                        VcpController(VehicleParams::robobee(), Gains::paper(3.0)),
                                        VcpController(VehicleParams::fuller2014(), g)};
  }();
  return c;
}

void check_steps(const VcpController& c, bool controller_sane, Bytes& in) {
  const Gains& g = c.gains();
  const StateCase x = read_state(in);
  const ReferenceCase ref = read_reference(in);
  const double b_hat = in.real(0.5 * g.b_lower, 2.0 * g.b_upper, g.b_lower);

  Expect exr = x.expect, exb = x.expect, exrb = x.expect;
  exr.add(ref.expect);
  exb.add(positive(b_hat), "b_hat");
  exrb.add(ref.expect);
  exrb.add(positive(b_hat), "b_hat");

  const bool sane = controller_sane && x.sane && ref.sane && b_hat >= Sane::drag[0] && b_hat <= Sane::drag[1];
  Input u_pfl;
  AdaptiveOutput out_track, out_adapt;
  double f4 = 0;
  const bool ok_pfl = outcome(
      exr, "VcpController::pfl", [&] { u_pfl = c.pfl(x.x, ref.ref); }, !sane);
  const bool ok_adapt = outcome(
      exb, "VcpController::adaptive", [&] { out_adapt = c.adaptive(x.x, b_hat); }, !sane);
  const bool ok_track = outcome(
      exrb, "VcpController::tracking", [&] { out_track = c.tracking(x.x, b_hat, ref.ref); }, !sane);
  const bool ok_f4 = outcome(
      exr, "VcpController::f4", [&] { f4 = c.f4(x.x, ref.ref); }, !sane);
  // whatever the magnitudes, a checked step that returns gave finite outputs (else DegenerateInput)
  const auto finite_out = [](const AdaptiveOutput& o) {
    return o.u.allFinite() && std::isfinite(o.f4) && std::isfinite(o.b_hat_dot);
  };
  FUZZ_CHECK(!ok_pfl || u_pfl.allFinite(), describe(x.x) + " " + describe_fields(ref.ref));
  FUZZ_CHECK(!ok_adapt || finite_out(out_adapt), describe(x.x) + " b_hat=" + format_double(b_hat));
  FUZZ_CHECK(!ok_track || finite_out(out_track),
             describe(x.x) + " " + describe_fields(ref.ref) + " b_hat=" + format_double(b_hat));
  FUZZ_CHECK(!ok_f4 || std::isfinite(f4), describe(x.x) + " " + describe_fields(ref.ref));
  double V = 0;
  const bool ok_V = outcome(exr, "lyapunov_V", [&] { V = lyapunov_V(c, x.x, ref.ref); });

  if (!(sane && ok_pfl && ok_adapt && ok_track && ok_f4 && ok_V)) return;
  const std::string ctx =
      describe(c) + " " + describe(x.x) + " " + describe_fields(ref.ref) + " b_hat=" + format_double(b_hat);

  // finite, and the unchecked versions (the simulator's inner loop) agree
  FUZZ_CHECK(u_pfl.allFinite(), ctx);
  FUZZ_CHECK(out_track.u.allFinite() && std::isfinite(out_track.f4) && std::isfinite(out_track.b_hat_dot), ctx);
  FUZZ_CHECK(out_adapt.u.allFinite() && std::isfinite(out_adapt.f4) && std::isfinite(out_adapt.b_hat_dot), ctx);
  FUZZ_CHECK(std::isfinite(V) && std::isfinite(f4), ctx);
  FUZZ_CHECK(c.pfl_unchecked(x.x, ref.ref) == u_pfl, ctx);
  const AdaptiveOutput un = c.tracking_unchecked(x.x, b_hat, ref.ref);
  FUZZ_CHECK(un.u == out_track.u && un.f4 == out_track.f4 && un.b_hat_dot == out_track.b_hat_dot, ctx);
  FUZZ_CHECK(f4 == out_track.f4, ctx);
  const AdaptiveOutput zero_ref = c.tracking_unchecked(x.x, b_hat, Reference());
  FUZZ_CHECK(zero_ref.u == out_adapt.u && zero_ref.f4 == out_adapt.f4, ctx);
  // (33) with b_hat = b_w is (15) with the reference
  FUZZ_CHECK(c.tracking_unchecked(x.x, c.params().b_w, ref.ref).u == u_pfl, ctx);

  // Eq. (31): the projection keeps b_hat in I_b
  const double bd = out_track.b_hat_dot, f = out_track.f4;
  if ((f < 0.0 && b_hat <= g.b_lower) || (f > 0.0 && b_hat >= g.b_upper))
    FUZZ_CHECK(bd == 0.0, ctx);
  else
    FUZZ_CHECK(bd == g.Gamma * f, ctx);

  // Eq. (23): V >= 0 (to rounding of 1 - R_33 and of nu^T P_v nu)
  const Vec6 xi = c.xi(x.x, ref.ref);
  const double V_scale = c.k_p() * c.P().norm() * xi.squaredNorm() + x.x.omega.squaredNorm() +
                         c.params().g / (c.params().l * c.transform().gamma());
  FUZZ_CHECK(V >= -1e-8 * V_scale, ctx + " V=" + format_double(V));

  // (16): under pfl with the plant equal to the model, xi_dot = (A_c - B_c K) xi
  const VehicleParams& p = c.params();
  const StateDerivative d = plant_derivative(p, x.x, u_pfl);
  Vec6 xi_dot = testing::eta_dot_chain_rule(c.transform(), x.x, d);
  xi_dot.head<3>() -= ref.ref.phi_dot;
  xi_dot.tail<3>() -= ref.ref.phi_ddot;
  const Vec6 expected = c.A_cl() * xi;
  const Vec3 I(p.I_xx, p.I_yy, p.I_zz);
  const double gl = c.transform().gamma() * p.l, w2 = x.x.omega.squaredNorm();
  const double v_w = x.x.v.norm() + p.l * x.x.omega.norm();
  const double w_scale = (I.maxCoeff() * w2 + u_pfl.tail<3>().norm() + p.b_w * p.l * v_w) / I.minCoeff();
  const double a_scale = p.g + gl * (w2 + w_scale) + p.b_w * v_w / p.m + std::abs(u_pfl(0)) + (c.K() * xi).norm() +
                         ref.ref.phi_ddot.norm();
  FUZZ_CHECK((xi_dot - expected).head<3>().norm() <=
                 1e-12 * (xi.tail<3>().norm() + ref.ref.phi_dot.norm() + gl * x.x.omega.norm()) + 1e-300,
             ctx);
  FUZZ_CHECK((xi_dot - expected).tail<3>().norm() <= 1e-8 * a_scale + 1e-300,
             ctx + " xi_dot " + format_matrix(xi_dot) + " vs (A_c - B_c K) xi " + format_matrix(expected));

  double V_dot = 0;
  outcome(Expect(), "lyapunov_V_dot", [&] { V_dot = lyapunov_V_dot(c, x.x, d, ref.ref); });
  FUZZ_CHECK(std::isfinite(V_dot), ctx);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  const uint8_t which = in.byte(0) % 8;
  if (which < 6) {
    check_steps(fixed_controllers()[which % 3], true, in);
    return 0;
  }
  const ParamsCase p = read_params(in);
  const GainsCase g = read_gains(in);
  Expect e = p.expect;
  e.add(g.expect);
  const WithContext with([&] { return describe_fields(p.p) + " " + describe_fields(g.g); });
  std::optional<VcpController> c;
  const bool sane = p.sane && g.sane;
  if (!outcome(
          e, "VcpController", [&] { c.emplace(p.p, g.g); }, /*allow_no_solution=*/!sane))
    return 0;
  const std::string ctx = describe_fields(p.p) + " " + describe_fields(g.g);
  FUZZ_CHECK(c->P().allFinite() && c->K().allFinite(), ctx);
  // whatever the magnitudes, an accepted controller has a finite, positive bound and k_p
  FUZZ_CHECK(std::isfinite(c->k_p_bound()) && c->k_p_bound() > 0.0 && std::isfinite(c->k_p()) && c->k_p() > 0.0,
             ctx + " k_p_bound=" + format_double(c->k_p_bound()) + " k_p=" + format_double(c->k_p()));
  // every eigenvalue of A_c - B_c K has real part < -k_c (section 7.1)
  const double re = Eigen::EigenSolver<Mat6>(c->A_cl(), false).eigenvalues().real().maxCoeff();
  FUZZ_CHECK(re < -g.g.k_c || !sane, ctx + " max Re eig(A_cl) = " + format_double(re));
  if (g.g.k_p && !g.g.allow_k_p_below_bound) FUZZ_CHECK(c->k_p() > c->k_p_bound(), ctx);
  check_steps(*c, sane, in);
  return 0;
}
