// Fuzz target: the plant, Eqs. (1)-(6): plant_derivative_checked must accept exactly the valid
// (params, x, u) and then return finite values for sane magnitudes; the unchecked
// plant_derivative, drag_force and drag_torque must survive any input (ASan/UBSan watch them).
#include "fuzz_common.hpp"

using namespace vcpflight;
using namespace vcpflight::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  const ParamsCase p = read_params(in);
  const StateCase x = read_state(in);
  const InputCase u = read_input(in);

  keep(plant_derivative(p.p, x.x, u.u));
  keep(drag_force(p.p, x.x));
  keep(drag_torque(p.p, x.x));

  Expect e = p.expect;
  e.add(x.expect);
  e.add(u.expect);
  StateDerivative d;
  if (!outcome(e, "plant_derivative_checked", [&] { d = plant_derivative_checked(p.p, x.x, u.u); })) return 0;
  if (!(p.sane && x.sane && u.sane)) return 0;

  const std::string ctx = describe(p.p, x.x) + " u=" + format_matrix(u.u);
  FUZZ_CHECK(all_finite(d), ctx);
  FUZZ_CHECK(d.r_dot == x.x.v, ctx);
  // Eq. (6): tau_aero = r_w x (...) has no component along r_w = l e3.
  const Vec3 tau = drag_torque(p.p, x.x);
  FUZZ_CHECK(tau.allFinite() && tau.z() == 0.0, ctx);
  // Eq. (5): the drag never feeds power into the motion of the centre of pressure.
  const Vec3 v_w = x.x.v + x.x.R * x.x.omega.cross(p.p.r_w());
  const Vec3 F = drag_force(p.p, x.x);
  FUZZ_CHECK(F.allFinite() && F.dot(v_w) <= 1e-12 * F.norm() * v_w.norm(), ctx);
  FUZZ_CHECK(state_distance(x.x, x.x) <= 2 * kRotationTolerance, ctx);  // R is a rotation to rounding only
  return 0;
}
