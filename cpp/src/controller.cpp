#include "vcpflight/controller.hpp"

#include <cmath>
#include <sstream>

#include "vcpflight/analysis.hpp"
#include "vcpflight/riccati.hpp"
#include "vcpflight/validation.hpp"

namespace vcpflight {

Mat6 paper_Q_c() {
  Vec6 d;
  d << 100.0, 100.0, 100.0, 10.0, 10.0, 10.0;
  return d.asDiagonal();
}

Mat3 paper_R_c() { return 0.01 * Mat3::Identity(); }

double gamma_from_mg_m_s(double gamma_mg_m_s) {
  require_positive(gamma_mg_m_s, "gamma_mg_m_s");
  return gamma_mg_m_s * 1e-12;
}

Gains Gains::paper(double k_c) {
  Gains g;
  g.k_c = k_c;
  return g;
}

void Gains::validate() const {
  require_positive(alpha, "gains.alpha");
  require_spd(Q_c, "gains.Q_c");
  require_spd(R_c, "gains.R_c");
  require_nonnegative(k_c, "gains.k_c");
  require_nonnegative(k_w, "gains.k_w");
  require_positive(Gamma, "gains.Gamma");
  require_positive(b_lower, "gains.b_lower");
  require_positive(b_upper, "gains.b_upper");
  if (!(b_lower < b_upper))
    throw_invalid("gains.b_lower must be < gains.b_upper (I_b = [b_lower, b_upper] with 0 < b_lower < b_upper), got "
                  "b_lower = " +
                  format_double(b_lower) + " and b_upper = " + format_double(b_upper));
  require_nonnegative(k_p, "gains.k_p (0 selects k_p_factor x the Lemma 2 bound)");
  if (!(std::isfinite(k_p_factor) && k_p_factor > 1.0))
    throw_invalid("gains.k_p_factor must be finite and > 1, got " + format_double(k_p_factor));
  if (k_p_grid < 2) throw_invalid("gains.k_p_grid must be >= 2, got " + std::to_string(k_p_grid));
}

std::string Gains::repr() const {
  std::ostringstream os;
  os << "Gains(alpha=" << format_double(alpha) << ", Q_c=" << format_matrix(Q_c) << ", R_c=" << format_matrix(R_c)
     << ", k_c=" << format_double(k_c) << ", k_w=" << format_double(k_w) << ", Gamma=" << format_double(Gamma)
     << ", b_lower=" << format_double(b_lower) << ", b_upper=" << format_double(b_upper)
     << ", k_p=" << format_double(k_p) << ", k_p_factor=" << format_double(k_p_factor)
     << ", k_p_grid=" << k_p_grid << ", allow_k_p_below_bound=" << (allow_k_p_below_bound ? "True" : "False") << ")";
  return os.str();
}

void Reference::validate(const char* name) const {
  require_finite(phi, {name, ".phi"});
  require_finite(phi_dot, {name, ".phi_dot"});
  require_finite(phi_ddot, {name, ".phi_ddot"});
}

std::string Reference::repr() const {
  return "Reference(phi=" + format_matrix(phi) + ", phi_dot=" + format_matrix(phi_dot) +
         ", phi_ddot=" + format_matrix(phi_ddot) + ")";
}

namespace {
const Gains& validated(const Gains& g) {
  g.validate();
  return g;
}
}  // namespace

VcpController::VcpController(const VehicleParams& model, const Gains& gains)
    : gains_(validated(gains)), tf_(model, gains.alpha) {
  const LqrResult lqr = vcp_lqr(gains_.Q_c, gains_.R_c, gains_.k_c);
  P_ = lqr.P;
  K_ = lqr.K;
  k_p_bound_ = lemma2_bound_max(tf_.params(), gains_.alpha, K_, gains_.Q_c, gains_.b_lower, gains_.b_upper,
                                gains_.k_p_grid);
  if (gains_.k_p == 0.0) {
    k_p_ = gains_.k_p_factor * k_p_bound_;
  } else {
    k_p_ = gains_.k_p;
    if (!(k_p_ > k_p_bound_) && !gains_.allow_k_p_below_bound)
      throw_invalid("gains.k_p must be > the Lemma 2 bound max_{b in I_b} lambda_M(S(b)) / lambda_m(Q_c) = " +
                    format_double(k_p_bound_) + " (Theorem 8), got " + format_double(k_p_) +
                    "; set allow_k_p_below_bound to study such values");
  }
  f4_gain_ = -2.0 * k_p_ * P_.rightCols<3>().transpose();
}

Mat6 VcpController::A_cl() const { return vcp_A_c() - vcp_B_c() * K_; }

Vec6 VcpController::xi_of(const Vec6& eta, const Reference& ref) {
  Vec6 e = eta;
  e.head<3>() -= ref.phi;
  e.tail<3>() -= ref.phi_dot;
  return e;
}

Vec6 VcpController::xi(const State& x, const Reference& ref) const { return xi_of(tf_.eta(x), ref); }

Input VcpController::control_law(const State& x, double b, const ControlTerms& t, const Vec6& xi,
                                 const Vec3& phi_ddot) const {
  const Vec3 lf2 = tf_.f1(x.R, x.omega) - b * t.drag;  // Eq. (10) with b
  const Vec3 w = -lf2 - K_ * xi + phi_ddot;
  Input u = tf_.M_pinv() * (x.R.transpose() * w);  // A^dagger(R) w
  u(3) -= gains_.k_w * x.omega.z();
  return u;
}

Input VcpController::pfl_unchecked(const State& x, const Reference& ref) const {
  const ControlTerms t = tf_.control_terms(x);
  return control_law(x, tf_.params().b_w, t, xi_of(t.eta, ref), ref.phi_ddot);
}

double VcpController::b_hat_dot(double b_hat, double f4) const {
  if ((f4 < 0.0 && b_hat <= gains_.b_lower) || (f4 > 0.0 && b_hat >= gains_.b_upper)) return 0.0;
  return gains_.Gamma * f4;
}

AdaptiveOutput VcpController::tracking_unchecked(const State& x, double b_hat, const Reference& ref) const {
  // Every shared subexpression once: R (omega x r_w) for eta2 and v_w, and R^T v_w for C1 v_w
  // and the second term of f4.
  const ControlTerms t = tf_.control_terms(x);
  const Vec6 e = xi_of(t.eta, ref);
  AdaptiveOutput out;
  out.u = control_law(x, b_hat, t, e, ref.phi_ddot);
  out.f4 = (f4_gain_ * e).dot(t.drag) - x.omega.dot(t.drag_torque_rate);
  out.b_hat_dot = b_hat_dot(b_hat, out.f4);
  return out;
}

Input VcpController::pfl(const State& x, const Reference& ref) const {
  x.validate("x");
  ref.validate("ref");
  return pfl_unchecked(x, ref);
}

AdaptiveOutput VcpController::adaptive(const State& x, double b_hat) const {
  x.validate("x");
  require_positive(b_hat, "b_hat");
  return tracking_unchecked(x, b_hat, Reference());
}

AdaptiveOutput VcpController::tracking(const State& x, double b_hat, const Reference& ref) const {
  x.validate("x");
  ref.validate("ref");
  require_positive(b_hat, "b_hat");
  return tracking_unchecked(x, b_hat, ref);
}

double VcpController::f4(const State& x, const Reference& ref) const {
  x.validate("x");
  ref.validate("ref");
  // f4 does not depend on b_hat; any positive value gives the same f4.
  return tracking_unchecked(x, gains_.b_lower, ref).f4;
}

std::string VcpController::repr() const {
  std::ostringstream os;
  os << "VcpController(k_p=" << format_double(k_p_) << ", k_p_bound=" << format_double(k_p_bound_)
     << ", params=" << params().repr() << ", gains=" << gains_.repr() << ")";
  return os.str();
}

}  // namespace vcpflight
