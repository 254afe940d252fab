// Uses the installed vcpflight package: the paper's RoboBee and gains (k_c = 3), one
// adaptive tracking step (33) from a 45 degree tilt, and a check of the exact property
// A(R) u = -L_f^2 eta1(x, b_hat) - K xi + phi_ddot that the controller is built on.
#include <cmath>
#include <cstdio>

#include <vcpflight/vcpflight.hpp>

int main() {
  using namespace vcpflight;
  const VehicleParams robobee = VehicleParams::robobee();
  const VcpController controller(robobee, Gains::paper(/*k_c=*/3.0));

  State x;
  x.r = Vec3(0.0, 0.0, 0.05);
  x.R = axis_angle(Vec3::UnitX(), M_PI / 4);
  Reference ref;
  ref.phi = Vec3(0.0, 0.1, 0.3);

  const double b_hat = controller.gains().b_lower;
  const AdaptiveOutput out = controller.tracking(x, b_hat, ref);
  std::printf("vcpflight %s: k_p = %.6g (Lemma 2 bound %.6g)\n", VCPFLIGHT_VERSION_STRING, controller.k_p(),
              controller.k_p_bound());
  std::printf("u = (T %.6g m/s^2, tau %.6g %.6g %.6g N m), b_hat_dot = %.6g\n", out.u(0), out.u(1), out.u(2), out.u(3),
              out.b_hat_dot);

  const VcpTransform& tf = controller.transform();
  const Vec3 lhs = tf.A(x.R) * out.u;
  const Vec3 rhs = -tf.lf2_eta1(x, b_hat) - controller.K() * controller.xi(x, ref) + ref.phi_ddot;
  const double err = (lhs - rhs).norm() / rhs.norm();
  std::printf("relative error of A(R) u: %.3g\n", err);
  if (!(err < 1e-12)) return 1;
  std::printf("example ok\n");
  return 0;
}
