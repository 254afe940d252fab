#pragma once
// What the fuzz targets share: a reader that maps arbitrary bytes to doubles (sane values most of
// the time, NaN, +-inf, subnormal, huge, negated or raw bit patterns otherwise), generators of
// parameters, states, inputs and references on top of it, an independent statement of what the
// library must accept (the rules of validation.hpp, re-derived here, in long double where it
// matters), and the check that an entry point either returns or throws InvalidArgument naming a
// bad argument, exactly as those rules say.
//
// A finding (an exception of another type, a valid argument rejected, an invalid one accepted, a
// non-finite or wrong output for valid input of physically sane magnitude) prints what it saw
// and aborts, so libFuzzer (or replay_main.cpp) reports it and keeps the input.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <variant>
#include <vector>

#include <Eigen/Eigenvalues>

#include "vcpflight/vcpflight.hpp"

namespace vcpflight::fuzz {

/// What the current input is, printed with a finding (set by a target, built only then).
inline std::function<std::string()>& context() {
  static std::function<std::string()> f;
  return f;
}

/// Sets context() for the lifetime of the object.
class WithContext {
 public:
  explicit WithContext(std::function<std::string()> f) { context() = std::move(f); }
  ~WithContext() { context() = nullptr; }
  WithContext(const WithContext&) = delete;
  WithContext& operator=(const WithContext&) = delete;
};

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "\n*** vcpflight fuzz finding: %s\n", what.c_str());
  if (context()) std::fprintf(stderr, "*** input: %s\n", context()().c_str());
  std::fflush(stderr);
  std::abort();
}

// The message is built only when the check fails.
#define FUZZ_CHECK(cond, message)                                                                       \
  do {                                                                                                  \
    if (!(cond)) ::vcpflight::fuzz::finding(std::string("FUZZ_CHECK(" #cond ") failed: ") + (message)); \
  } while (0)

// ------------------------------------------------------------------------------------------
// Bytes to values
// ------------------------------------------------------------------------------------------

/// Reads values from the fuzz input; when it runs out, every read returns its nominal value, so
/// that a short input is a valid, ordinary case.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  bool empty() const { return n_ == 0; }

  uint8_t byte(uint8_t nominal = 0) {
    if (n_ == 0) return nominal;
    --n_;
    return *p_++;
  }
  uint16_t u16(uint16_t nominal = 0) {
    if (n_ < 2) return nominal;
    const uint16_t v = static_cast<uint16_t>(p_[0] | (p_[1] << 8));
    p_ += 2;
    n_ -= 2;
    return v;
  }
  /// An integer in [lo, hi].
  int pick(int lo, int hi, int nominal) {
    if (n_ == 0) return nominal;
    return lo + static_cast<int>(byte() % static_cast<unsigned>(hi - lo + 1));
  }
  bool flag(bool nominal = false) { return n_ == 0 ? nominal : (byte() & 1) != 0; }

  /// A double: usually in [lo, hi] (the sane range of the quantity), otherwise NaN, +-inf, 0,
  /// -0, the extremes of double, subnormals, a negated sane value, a power of ten from 1e-320 to
  /// 1e320, a sane value scaled out of range, or any 64-bit pattern.
  double real(double lo, double hi, double nominal) {
    if (n_ == 0) return nominal;
    const uint8_t tag = byte() % 16;
    switch (tag) {
      case 9:
        return nominal;
      case 10: {  // any bit pattern
        uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits |= static_cast<uint64_t>(byte()) << (8 * i);
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
      }
      case 11: {
        static const double special[] = {0.0,
                                         -0.0,
                                         std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::infinity(),
                                         -std::numeric_limits<double>::infinity(),
                                         std::numeric_limits<double>::max(),
                                         -std::numeric_limits<double>::max(),
                                         std::numeric_limits<double>::min(),
                                         std::numeric_limits<double>::denorm_min(),
                                         -std::numeric_limits<double>::denorm_min(),
                                         std::numeric_limits<double>::epsilon(),
                                         1e300,
                                         -1e300,
                                         1e-300,
                                         1e154,
                                         1e-154,
                                         1.0,
                                         -1.0,
                                         lo,
                                         hi,
                                         nominal};
        return special[byte() % (sizeof special / sizeof special[0])];
      }
      case 12:
        return -sane(lo, hi);
      case 13: {  // +-10^e, e in [-320, 320]: subnormal to overflow
        const uint8_t b = byte();
        const double e = -320.0 + 640.0 * (b >> 1) / 127.0;
        return (b & 1 ? -1.0 : 1.0) * std::pow(10.0, e);
      }
      case 14: {  // finite but out of the sane range: a sane value times 10^k, k in [-40, 40]
        const double s = sane(lo, hi);
        return s * std::pow(10.0, static_cast<double>(static_cast<int>(byte() % 81) - 40));
      }
      case 15:
        return byte() & 1 ? lo : hi;
      default:
        return sane(lo, hi);
    }
  }

 private:
  double sane(double lo, double hi) { return lo + (hi - lo) * (u16(32768) / 65535.0); }
  const uint8_t* p_;
  size_t n_;
};

// ------------------------------------------------------------------------------------------
// What must be accepted
// ------------------------------------------------------------------------------------------

/// valid: the library must accept; invalid: it must throw InvalidArgument; either: within
/// rounding of a tolerance, both are right.
enum class Verdict { valid, either, invalid };

/// The verdict on one call's arguments and the names a rejection may give.
struct Expect {
  Verdict verdict = Verdict::valid;
  std::vector<std::string> bad;  // names of the arguments that are invalid (or either)
  void add(Verdict v, const std::string& name) {
    if (v == Verdict::valid) return;
    bad.push_back(name);
    if (v == Verdict::invalid || verdict == Verdict::invalid)
      verdict = Verdict::invalid;
    else
      verdict = Verdict::either;
  }
  void add(const Expect& other) {
    for (const auto& n : other.bad) bad.push_back(n);
    if (other.verdict == Verdict::invalid || verdict == Verdict::invalid)
      verdict = Verdict::invalid;
    else if (other.verdict == Verdict::either || verdict == Verdict::either)
      verdict = Verdict::either;
  }
};

inline Verdict positive(double v) { return std::isfinite(v) && v > 0.0 ? Verdict::valid : Verdict::invalid; }
inline Verdict nonnegative(double v) { return std::isfinite(v) && v >= 0.0 ? Verdict::valid : Verdict::invalid; }
template <class M>
Verdict finite(const M& m) {
  return m.allFinite() ? Verdict::valid : Verdict::invalid;
}
/// value <= tol is valid and value > tol invalid, with a band of a factor 2 either side where
/// rounding may decide (the library computes in double, we in long double).
inline Verdict within(long double value, double tol) {
  if (!(value <= 2.0L * tol)) return Verdict::invalid;
  return value <= 0.5L * tol ? Verdict::valid : Verdict::either;
}

/// ||R^T R - I||_F and det R - 1 in long double.
inline Verdict rotation_verdict(const Mat3& R) {
  if (!R.allFinite()) return Verdict::invalid;
  long double orth2 = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      long double s = 0;
      for (int k = 0; k < 3; ++k) s += static_cast<long double>(R(k, i)) * R(k, j);
      const long double e = s - (i == j ? 1.0L : 0.0L);
      orth2 += e * e;
    }
  const long double a = R(0, 0), b = R(0, 1), c = R(0, 2), d = R(1, 0), e = R(1, 1), f = R(1, 2), g = R(2, 0),
                    h = R(2, 1), k = R(2, 2);
  const long double det = a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g);
  const Verdict v1 = within(std::sqrt(orth2), kRotationTolerance);
  const Verdict v2 = within(std::fabs(det - 1.0L), kRotationTolerance);
  if (v1 == Verdict::invalid || v2 == Verdict::invalid) return Verdict::invalid;
  return v1 == Verdict::either || v2 == Verdict::either ? Verdict::either : Verdict::valid;
}

/// The rules of require_spd (spd) or require_spsd (!spd) for a finite square matrix, computed on
/// the matrix scaled by its largest entry (so that huge or tiny entries neither overflow nor
/// underflow), with bands where rounding may decide.
/// The rule of require_symmetric (square, finite, symmetric to 1e-10 relative), on the matrix
/// scaled by its largest entry.
inline Verdict symmetric_verdict(const Eigen::MatrixXd& m) {
  if (m.rows() != m.cols() || m.rows() == 0 || !m.allFinite()) return Verdict::invalid;
  const double s = m.cwiseAbs().maxCoeff();
  if (s == 0.0) return Verdict::valid;
  const Eigen::MatrixXd ms = m / s;
  // the library's asymmetry is ||M - M^T||_F / max(1, ||M||_F); ours on the scaled matrix, so
  // the band is wide: a factor of 2 around 1e-10 and the ratio of the two scalings.
  // (in long double: s * ||ms|| overflows double for entries near 1.8e308, and inf made every such
  // matrix look symmetric)
  const long double true_norm = static_cast<long double>(s) * ms.norm();
  const long double asym = static_cast<long double>((ms - ms.transpose()).norm()) * s / std::max(1.0L, true_norm);
  return within(asym, 1e-10);
}

inline Verdict symmetric_definite_verdict(const Eigen::MatrixXd& m, bool spd) {
  if (m.rows() != m.cols() || m.rows() == 0 || !m.allFinite()) return Verdict::invalid;
  const double s = m.cwiseAbs().maxCoeff();
  if (s == 0.0) return spd ? Verdict::invalid : Verdict::valid;
  const Eigen::MatrixXd ms = m / s;
  Verdict v = symmetric_verdict(m);
  if (v == Verdict::invalid) return v;
  // near the ends of double the library's absolute floors (1e-300) and overflow decide
  if (s < 1e-290 || s > 1e290) return Verdict::either;
  const Eigen::VectorXd ev =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (ms + ms.transpose()), Eigen::EigenvaluesOnly).eigenvalues();
  const double lmax = ev.cwiseAbs().maxCoeff();
  if (spd) {
    if (ev(0) <= -1e-13 * lmax) return Verdict::invalid;
    // a smallest eigenvalue near rounding: either
    if (ev(0) <= 1e-13 * lmax) v = Verdict::either;
  } else {
    if (ev(0) < -2e-12 * lmax) return Verdict::invalid;
    if (ev(0) < -0.5e-12 * lmax) v = Verdict::either;
  }
  return v;
}

/// Runs f, which calls one checked entry point. Returns true when it returned. A rejection must
/// be an InvalidArgument whose message starts with the name of an argument in e.bad (then a
/// space); NoStabilizingSolution and DegenerateInput are allowed for valid input only when
/// allow_no_solution (inputs outside the sane ranges).
/// Anything else is a finding.
template <class F>
bool outcome(const Expect& e, const char* what, F&& f, bool allow_no_solution = false) {
  try {
    f();
  } catch (const NoStabilizingSolution& ex) {
    if (e.verdict != Verdict::invalid && !allow_no_solution)
      finding(std::string(what) + " threw NoStabilizingSolution for valid input: " + ex.what());
    return false;
  } catch (const DegenerateInput& ex) {
    // valid inputs of extreme magnitude that combine into a non-finite result: allowed where a
    // missing solution is (out of the sane ranges), and the message names an input and its value
    if (e.verdict == Verdict::valid && !allow_no_solution)
      finding(std::string(what) + " refused valid input of sane magnitude as degenerate: " + ex.what());
    const std::string msg = ex.what();
    if (msg.find(" = ") == std::string::npos || msg.find(" makes ") == std::string::npos)
      finding(std::string(what) + " threw DegenerateInput without naming an input and its value: " + msg);
    return false;
  } catch (const InvalidArgument& ex) {
    if (e.verdict == Verdict::valid) finding(std::string(what) + " rejected a valid argument: " + ex.what());
    const std::string msg = ex.what();
    bool named = false;
    for (const auto& n : e.bad) named = named || msg.compare(0, n.size() + 1, n + " ") == 0;
    if (!named) {
      std::string names;
      for (const auto& n : e.bad) names += (names.empty() ? "" : ", ") + n;
      finding(std::string(what) + " rejected with a message that names none of the bad arguments {" + names +
              "}: " + msg);
    }
    return false;
  } catch (const std::exception& ex) {
    finding(std::string(what) + " threw " + typeid(ex).name() + " (not InvalidArgument): " + ex.what());
  } catch (...) {
    finding(std::string(what) + " threw something that is not a std::exception");
  }
  if (e.verdict == Verdict::invalid) {
    std::string names;
    for (const auto& n : e.bad) names += (names.empty() ? "" : ", ") + n;
    finding(std::string(what) + " accepted invalid arguments {" + names + "}");
  }
  return true;
}

// ------------------------------------------------------------------------------------------
// Generators
// ------------------------------------------------------------------------------------------

/// Physically sane ranges: from a 1 mg insect robot to a 10 kg drone, generously.
struct Sane {
  static constexpr double mass[2] = {1e-6, 10.0};
  static constexpr double inertia[2] = {1e-13, 1.0};
  static constexpr double length[2] = {1e-4, 1.0};
  static constexpr double drag[2] = {1e-7, 1.0};
  static constexpr double gravity[2] = {0.1, 30.0};
  static constexpr double position = 1e3;      // |r_i|, |phi_i| [m]
  static constexpr double velocity = 1e2;      // |v_i|, |phi_dot_i| [m/s]
  static constexpr double rate = 1e4;          // |omega_i| [rad/s]
  static constexpr double acceleration = 1e4;  // |phi_ddot_i|, |T| [m/s^2]
  static constexpr double torque = 1.0;        // |tau_i| [N m]
};

inline bool inside(double v, const double (&range)[2]) { return v >= range[0] && v <= range[1]; }
inline bool bounded(const Vec3& v, double bound) { return v.allFinite() && v.cwiseAbs().maxCoeff() <= bound; }

struct ParamsCase {
  VehicleParams p;
  Expect expect;
  bool sane = true;
};

/// Either one of the named parameter sets or all seven fields from the bytes.
inline ParamsCase read_params(Bytes& in) {
  ParamsCase c;
  const uint8_t mode = in.byte(0) % 4;
  if (mode == 1) c.p = VehicleParams::fuller2014();
  if (mode >= 2) {
    const VehicleParams d;
    c.p.m = in.real(Sane::mass[0], Sane::mass[1], d.m);
    c.p.I_xx = in.real(Sane::inertia[0], Sane::inertia[1], d.I_xx);
    c.p.I_yy = in.real(Sane::inertia[0], Sane::inertia[1], d.I_yy);
    c.p.I_zz = in.real(Sane::inertia[0], Sane::inertia[1], d.I_zz);
    c.p.l = in.real(Sane::length[0], Sane::length[1], d.l);
    c.p.b_w = in.real(Sane::drag[0], Sane::drag[1], d.b_w);
    c.p.g = in.real(Sane::gravity[0], Sane::gravity[1], d.g);
  }
  const VehicleParams& p = c.p;
  c.expect.add(positive(p.m), "params.m");
  c.expect.add(positive(p.I_xx), "params.I_xx");
  c.expect.add(positive(p.I_yy), "params.I_yy");
  c.expect.add(positive(p.I_zz), "params.I_zz");
  c.expect.add(positive(p.l), "params.l");
  c.expect.add(positive(p.b_w), "params.b_w");
  c.expect.add(positive(p.g), "params.g");
  c.sane = inside(p.m, Sane::mass) && inside(p.I_xx, Sane::inertia) && inside(p.I_yy, Sane::inertia) &&
           inside(p.I_zz, Sane::inertia) && inside(p.l, Sane::length) && inside(p.b_w, Sane::drag) &&
           inside(p.g, Sane::gravity);
  return c;
}

inline Vec3 read_vec3(Bytes& in, double bound, const Vec3& nominal) {
  return Vec3(in.real(-bound, bound, nominal.x()), in.real(-bound, bound, nominal.y()),
              in.real(-bound, bound, nominal.z()));
}

/// An attitude: a normalised quaternion, exp of a rotation vector, nine raw entries, a rotation
/// perturbed by up to a few times the tolerance, the identity, or a reflection.
inline Mat3 read_rotation(Bytes& in) {
  auto quaternion = [&] { return Vec4(in.real(-1, 1, 1), in.real(-1, 1, 0), in.real(-1, 1, 0), in.real(-1, 1, 0)); };
  switch (in.byte(6) % 8) {
    case 0:
    case 1:
    case 2:
      return quat_to_rot(quaternion());
    case 3:
      return exp_so3(read_vec3(in, 10.0, Vec3::Zero()));
    case 4: {
      Mat3 R;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) R(i, j) = in.real(-1.5, 1.5, i == j ? 1.0 : 0.0);
      return R;
    }
    case 5: {
      Mat3 R = quat_to_rot(quaternion());
      const double eps = in.real(0.0, 3e-9, 0.0);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) R(i, j) += eps * in.real(-1, 1, 0);
      return R;
    }
    case 7:
      return -quat_to_rot(quaternion());
    default:
      return Mat3::Identity();
  }
}

struct StateCase {
  State x;
  Expect expect;
  bool sane = true;
};

inline StateCase read_state(Bytes& in, const std::string& name = "x") {
  StateCase c;
  c.x.r = read_vec3(in, Sane::position, Vec3(0, 0, 0.05));
  c.x.R = read_rotation(in);
  c.x.v = read_vec3(in, Sane::velocity, Vec3::Zero());
  c.x.omega = read_vec3(in, Sane::rate, Vec3::Zero());
  // the order of State::validate: r, v, omega, R
  c.expect.add(finite(c.x.r), name + ".r");
  c.expect.add(finite(c.x.v), name + ".v");
  c.expect.add(finite(c.x.omega), name + ".omega");
  c.expect.add(rotation_verdict(c.x.R), name + ".R");
  c.sane = c.expect.verdict == Verdict::valid && bounded(c.x.r, Sane::position) && bounded(c.x.v, Sane::velocity) &&
           bounded(c.x.omega, Sane::rate);
  return c;
}

struct InputCase {
  Input u;
  Expect expect;
  bool sane = true;
};

inline InputCase read_input(Bytes& in) {
  InputCase c;
  c.u << in.real(-Sane::acceleration, Sane::acceleration, 9.81), read_vec3(in, Sane::torque, Vec3::Zero());
  c.expect.add(finite(c.u), "u");
  c.sane =
      c.u.allFinite() && std::abs(c.u(0)) <= Sane::acceleration && c.u.tail<3>().cwiseAbs().maxCoeff() <= Sane::torque;
  return c;
}

struct ReferenceCase {
  Reference ref;
  Expect expect;
  bool sane = true;
};

inline ReferenceCase read_reference(Bytes& in) {
  ReferenceCase c;
  if (in.flag(false)) {
    c.ref.phi = read_vec3(in, Sane::position, Vec3::Zero());
    c.ref.phi_dot = read_vec3(in, Sane::velocity, Vec3::Zero());
    c.ref.phi_ddot = read_vec3(in, Sane::acceleration, Vec3::Zero());
  }
  c.expect.add(finite(c.ref.phi), "ref.phi");
  c.expect.add(finite(c.ref.phi_dot), "ref.phi_dot");
  c.expect.add(finite(c.ref.phi_ddot), "ref.phi_ddot");
  c.sane = bounded(c.ref.phi, Sane::position) && bounded(c.ref.phi_dot, Sane::velocity) &&
           bounded(c.ref.phi_ddot, Sane::acceleration);
  return c;
}

/// A symmetric matrix whose eigenvalues should lie in [lo, hi] (sane), or one that is not:
/// nominal, a diagonal, a Householder reflection of a diagonal (symmetric to rounding only),
/// L L^T + delta I, raw entries, or the symmetric part of raw entries (often indefinite).
template <int N>
Eigen::Matrix<double, N, N> read_symmetric(Bytes& in, double lo, double hi, const Eigen::Matrix<double, N, N>& nominal,
                                           bool& sane) {
  using M = Eigen::Matrix<double, N, N>;
  using V = Eigen::Matrix<double, N, 1>;
  sane = false;
  const uint8_t mode = in.byte(0) % 6;
  if (mode == 0) {
    sane = true;
    return nominal;
  }
  V d;
  for (int i = 0; i < N; ++i) d(i) = in.real(lo, hi, nominal(i, i));
  const bool d_sane = (d.array() >= lo).all() && (d.array() <= hi).all();
  switch (mode) {
    case 1:
      sane = d_sane;
      return d.asDiagonal();
    case 2: {
      V v;
      for (int i = 0; i < N; ++i) v(i) = in.real(-1, 1, i == 0 ? 1.0 : 0.0);
      const double n2 = v.squaredNorm();
      if (!(n2 > 1e-6 && n2 < 1e6)) return d.asDiagonal();
      const M H = M::Identity() - (2.0 / n2) * v * v.transpose();
      sane = d_sane;
      return H * d.asDiagonal() * H;
    }
    case 3: {
      M L = M::Zero();
      for (int i = 0; i < N; ++i)
        for (int j = 0; j <= i; ++j) L(i, j) = in.real(-1, 1, i == j ? 1.0 : 0.0);
      const M S = std::sqrt(hi / (4.0 * N)) * L;
      const M out = S * S.transpose() + d.minCoeff() * M::Identity();
      sane = d_sane && L.allFinite() && L.cwiseAbs().maxCoeff() <= 1.0;
      return out;
    }
    case 4: {
      M m;
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) m(i, j) = in.real(-hi, hi, nominal(i, j));
      return m;
    }
    default: {
      M m;
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) m(i, j) = in.real(-hi, hi, nominal(i, j));
      return 0.5 * (m + m.transpose());
    }
  }
}

struct GainsCase {
  Gains g;
  Expect expect;
  bool sane = true;
  bool explicit_k_p = false;
};

inline GainsCase read_gains(Bytes& in) {
  GainsCase c;
  Gains& g = c.g;
  const Gains d = Gains::paper(in.flag() ? 3.0 : 0.0);
  g = d;
  g.k_p_grid = 17;  // the default 1001 would make each made controller 60 times slower
  if (in.flag()) {
    bool q_sane = false, r_sane = false;
    g.alpha = in.real(1e-2, 1e2, d.alpha);
    g.Q_c = read_symmetric<6>(in, 1e-3, 1e6, d.Q_c, q_sane);
    g.R_c = read_symmetric<3>(in, 1e-6, 1e3, d.R_c, r_sane);
    g.k_c = in.real(0.0, 10.0, d.k_c);
    g.k_w = in.real(0.0, 1.0, d.k_w);
    g.Gamma = in.real(1e-20, 1.0, d.Gamma);
    g.b_lower = in.real(1e-7, 1e-2, d.b_lower);
    g.b_upper = g.b_lower * in.real(1.01, 100.0, d.b_upper / d.b_lower);
    c.explicit_k_p = in.byte(0) % 4 == 0;
    if (c.explicit_k_p) g.k_p = in.real(1.0, 1e15, 0.0);
    g.k_p_factor = in.real(1.0001, 100.0, d.k_p_factor);
    g.k_p_grid = in.pick(-2, 64, g.k_p_grid);
    g.allow_k_p_below_bound = in.flag();
    c.sane = q_sane && r_sane && g.alpha >= 1e-2 && g.alpha <= 1e2 && g.k_c <= 10.0 && g.k_w <= 1.0 &&
             g.Gamma >= 1e-20 && g.Gamma <= 1.0 && g.b_lower >= 1e-7 && g.b_upper <= 1.0 &&
             (!g.k_p || *g.k_p <= 1e15) && g.k_p_factor <= 100.0;
  }
  Expect& e = c.expect;
  e.add(positive(g.alpha), "gains.alpha");
  e.add(symmetric_definite_verdict(g.Q_c, true), "gains.Q_c");
  e.add(symmetric_definite_verdict(g.R_c, true), "gains.R_c");
  e.add(nonnegative(g.k_c), "gains.k_c");
  e.add(nonnegative(g.k_w), "gains.k_w");
  e.add(positive(g.Gamma), "gains.Gamma");
  e.add(positive(g.b_lower), "gains.b_lower");
  e.add(positive(g.b_upper), "gains.b_upper");
  if (positive(g.b_lower) == Verdict::valid && positive(g.b_upper) == Verdict::valid && !(g.b_lower < g.b_upper))
    e.add(Verdict::invalid, "gains.b_lower");
  if (g.k_p) e.add(positive(*g.k_p), "gains.k_p");  // not given: k_p_factor x the bound
  e.add(std::isfinite(g.k_p_factor) && g.k_p_factor > 1.0 ? Verdict::valid : Verdict::invalid, "gains.k_p_factor");
  e.add(g.k_p_grid >= 2 ? Verdict::valid : Verdict::invalid, "gains.k_p_grid");
  // An explicit k_p must exceed the Lemma 2 bound (unknown here): either; checked after.
  if (g.k_p && !g.allow_k_p_below_bound) e.add(Verdict::either, "gains.k_p");
  c.sane = c.sane && e.verdict != Verdict::invalid;
  return c;
}

inline bool all_finite(const StateDerivative& d) {
  return d.r_dot.allFinite() && d.R_dot.allFinite() && d.v_dot.allFinite() && d.omega_dot.allFinite();
}

/// x as the fuzz targets report it: "r=[...] R=[[...], ...] v=[...] omega=[...]".
inline std::string describe(const State& x) {
  return "r=" + format_matrix(x.r) + " R=" + format_matrix(x.R) + " v=" + format_matrix(x.v) +
         " omega=" + format_matrix(x.omega);
}

template <class T>
inline constexpr bool is_optional_v = false;
template <class T>
inline constexpr bool is_optional_v<std::optional<T>> = true;

/// A value with a field list (fields.hpp) of numbers and Eigen vectors as "field=value ...", for
/// a failure's context (C++ terms; the Python repr is the bindings').
template <class S>
std::string describe_fields(const S& s) {
  std::string out;
  for_each_field<S>([&](const auto& f) {
    const auto& v = f.get(s);
    std::string text;
    using V = std::decay_t<decltype(v)>;
    if constexpr (std::is_arithmetic_v<V>)
      text = format_double(v);
    else if constexpr (is_optional_v<V>)
      text = v ? format_double(*v) : "none";
    else
      text = format_matrix(v);
    out += (out.empty() ? "" : " ") + std::string(f.name) + "=" + text;
  });
  return out;
}

inline std::string describe(const VehicleParams& p, const State& x) { return describe_fields(p) + " " + describe(x); }

/// A controller by its gains: "k_p=... <params> <gains>".
inline std::string describe(const VcpController& c) {
  return "k_p=" + format_double(c.k_p()) + " " + describe_fields(c.params()) + " " + describe_fields(c.gains());
}

inline std::string describe(const ReferenceTrajectory& r) {
  return std::visit(
      [](const auto& v) -> std::string {
        if constexpr (has_fields_v<std::decay_t<decltype(v)>>)
          return describe_fields(v);
        else
          return "sampled reference of " + std::to_string(v.times().size()) + " samples";
      },
      r);
}

/// Keeps a value alive so that the optimiser cannot drop an unchecked call.
template <class T>
void keep(const T& v) {
  asm volatile("" : : "r"(&v) : "memory");
}

}  // namespace vcpflight::fuzz
