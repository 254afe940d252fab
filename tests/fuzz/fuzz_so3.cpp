// Fuzz target: the rotation helpers of so3.hpp and the rotation / unit-quaternion checks.
// Over any doubles: hat and vee are exact inverses, exp_so3 is a rotation that fixes its axis,
// log_so3 inverts it, quat_to_rot gives a rotation for every nonzero finite q (as documented),
// rot_to_quat inverts it, the Hamilton product composes rotations, axis_angle rotates by the
// angle about the axis, project_to_so3 returns a rotation, and the checked functions accept
// exactly what the rules accept.
#include "fuzz_common.hpp"

using namespace vcpflight;
using namespace vcpflight::fuzz;

namespace {

const double kPi = 3.14159265358979323846;

bool is_rotation(const Mat3& R, double tol) {
  return R.allFinite() && orthonormality_error(R) <= tol && std::abs(R.determinant() - 1.0) <= tol;
}

/// v / |v| without overflow or underflow (v finite, nonzero).
template <class V>
V unit(const V& v) {
  const V s = v / v.cwiseAbs().maxCoeff();
  return s / s.norm();
}

void check_hat_vee(Bytes& in) {
  const Vec3 w = read_vec3(in, 1e3, Vec3(1, 2, 3));
  const Mat3 W = hat(w);
  const std::string ctx = "w=" + format_matrix(w);
  if (!w.allFinite()) return;
  FUZZ_CHECK((W + W.transpose()).isZero(0.0), ctx);
  if (w.cwiseAbs().maxCoeff() < 1e307) FUZZ_CHECK(vee(W) == w, ctx);
}

void check_exp_log(Bytes& in) {
  const Vec3 phi = read_vec3(in, 10.0, Vec3(0.1, -0.2, 0.3));
  const Mat3 R = exp_so3(phi);
  const std::string ctx = "phi=" + format_matrix(phi) + " exp=" + format_matrix(R);
  if (!(phi.allFinite() && phi.cwiseAbs().maxCoeff() <= 1e6)) return;
  FUZZ_CHECK(is_rotation(R, 1e-13), ctx);
  FUZZ_CHECK((R * phi - phi).norm() <= 1e-12 * phi.norm(), ctx);
  const Vec3 back = log_so3(R);
  FUZZ_CHECK(back.allFinite() && back.norm() <= kPi * (1 + 1e-12), ctx);
  FUZZ_CHECK((exp_so3(back) - R).norm() <= 1e-12, ctx + " log=" + format_matrix(back));
}

void check_rotation_inputs(Bytes& in) {
  const Mat3 R = read_rotation(in);
  Expect e;
  e.add(rotation_verdict(R), "R");
  const bool ok = outcome(e, "require_rotation", [&] { require_rotation(R, "R"); });
  keep(rot_to_quat(R));
  keep(log_so3(R));
  keep(tilt_angle(R));
  if (!ok) return;
  const std::string ctx = "R=" + format_matrix(R);
  const Vec3 phi = log_so3(R);
  FUZZ_CHECK(phi.allFinite() && phi.norm() <= kPi * (1 + 1e-12), ctx);
  FUZZ_CHECK((exp_so3(phi) - R).norm() <= 1e-8, ctx + " log=" + format_matrix(phi));
  const Vec4 q = rot_to_quat(R);
  FUZZ_CHECK(q.allFinite() && std::abs(q.norm() - 1.0) <= 1e-15 && q(0) >= 0.0, ctx);
  FUZZ_CHECK((quat_to_rot(q) - R).norm() <= 1e-8, ctx + " q=" + format_matrix(q));
  const double tilt = tilt_angle(R);
  FUZZ_CHECK(tilt >= 0.0 && tilt <= kPi && std::abs(std::cos(tilt) - R(2, 2)) <= 1e-8, ctx);
  FUZZ_CHECK(rotation_distance(R, R) <= 1e-8, ctx);
  FUZZ_CHECK((project_to_so3(R) - R).norm() <= 1e-8, ctx);
}

void check_quaternions(Bytes& in) {
  const Vec4 q(in.real(-1, 1, 1), in.real(-1, 1, 0), in.real(-1, 1, 0), in.real(-1, 1, 0));
  const Vec4 p(in.real(-1, 1, 0.5), in.real(-1, 1, 0.5), in.real(-1, 1, 0.5), in.real(-1, 1, 0.5));
  const Vec3 w = read_vec3(in, Sane::rate, Vec3(1, 2, 3));
  const std::string ctx = "q=" + format_matrix(q) + " p=" + format_matrix(p);
  keep(quat_to_rot(q));
  keep(quat_multiply(p, q));
  keep(quat_derivative(q, w));

  // quat_to_rot_checked: finite and | ||q|| - 1 | <= kQuaternionTolerance
  Expect e;
  if (!q.allFinite()) {
    e.add(Verdict::invalid, "q");
  } else {
    long double n2 = 0;
    for (int i = 0; i < 4; ++i) n2 += static_cast<long double>(q(i)) * q(i);
    e.add(within(std::fabs(std::sqrt(n2) - 1.0L), kQuaternionTolerance), "q");
  }
  outcome(e, "quat_to_rot_checked", [&] { keep(quat_to_rot_checked(q, "q")); });

  // "q is normalised first, so the result is an exact rotation for any nonzero q"
  if (!(q.allFinite() && !q.isZero(0.0))) return;
  const Mat3 R = quat_to_rot(q);
  FUZZ_CHECK(is_rotation(R, 1e-13), ctx + " R=" + format_matrix(R));
  const Vec4 qu = unit(q), back = rot_to_quat(R);
  FUZZ_CHECK(std::min((back - qu).norm(), (back + qu).norm()) <= 1e-12, ctx + " back=" + format_matrix(back));
  if (!(p.allFinite() && !p.isZero(0.0))) return;
  const Vec4 pu = unit(p);
  FUZZ_CHECK((quat_to_rot(quat_multiply(pu, qu)) - quat_to_rot(pu) * R).norm() <= 1e-13, ctx);
  if (bounded(w, Sane::rate)) {
    const Vec4 dq = quat_derivative(qu, w);
    FUZZ_CHECK(dq.allFinite() && std::abs(dq.dot(qu)) <= 1e-15 * w.cwiseAbs().maxCoeff() + 1e-300,  // subnormal w
               ctx + " w=" + format_matrix(w));
  }
}

void check_axis_angle(Bytes& in) {
  const Vec3 axis = read_vec3(in, 1.0, Vec3(0, 0, 1));
  const double angle = in.real(-10.0, 10.0, 0.5);
  Expect e;
  e.add(finite(axis), "axis");
  e.add(std::isfinite(angle) ? Verdict::valid : Verdict::invalid, "angle");
  if (axis.allFinite() && axis.isZero(0.0)) e.add(Verdict::invalid, "axis");
  Mat3 R;
  if (!outcome(e, "axis_angle", [&] { R = axis_angle(axis, angle); })) return;
  if (!(std::abs(angle) <= 1e6)) return;
  const std::string ctx = "axis=" + format_matrix(axis) + " angle=" + format_double(angle) + " R=" + format_matrix(R);
  const Vec3 a = unit(axis);
  FUZZ_CHECK(is_rotation(R, 1e-13), ctx);
  FUZZ_CHECK((R * a - a).norm() <= 1e-12, ctx);
  // the angle of exp_so3(a angle) is |a angle|, which is angle only to a few ulps of it
  const double ulps = 8 * std::numeric_limits<double>::epsilon() * std::abs(angle);
  FUZZ_CHECK(std::abs(R.trace() - (1.0 + 2.0 * std::cos(angle))) <= 1e-12 + 2 * ulps, ctx);
}

void check_projection(Bytes& in) {
  Mat3 M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M(i, j) = in.real(-2, 2, i == j ? 1.0 : 0.0);
  Expect e;
  e.add(finite(M), "M");
  Mat3 R;
  if (!outcome(e, "project_to_so3", [&] { R = project_to_so3(M); })) return;
  keep(orthonormality_error(M));
  const std::string ctx = "M=" + format_matrix(M) + " R=" + format_matrix(R);
  FUZZ_CHECK(is_rotation(R, 1e-12), ctx);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  switch (in.byte(0) % 6) {
    case 0:
      check_hat_vee(in);
      break;
    case 1:
      check_exp_log(in);
      break;
    case 2:
      check_rotation_inputs(in);
      break;
    case 3:
      check_quaternions(in);
      break;
    case 4:
      check_axis_angle(in);
      break;
    default:
      check_projection(in);
  }
  return 0;
}
