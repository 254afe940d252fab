// A user controller in the Simulator, from the installed vcpflight package: a hover
// controller with an integral of the altitude error as its internal state z (implementing
// vcpflight::ControllerBase), run for 8 s from a 30 degree tilt 2 cm below its target.
#include <cmath>
#include <cstdio>
#include <memory>

#include <vcpflight/vcpflight.hpp>

namespace {

using namespace vcpflight;

class HoverPid : public ControllerBase {
 public:
  explicit HoverPid(const VehicleParams& p) : p_(p) {}
  ControlOutput control(double, const State& x, const Reference& ref, double z) const override {
    const Vec3 e = x.r - ref.phi;  // this controller regulates its CoM to phi
    ControlOutput out;
    // altitude: PID on e_z (z = integral of e_z), divided by the cosine of the tilt
    out.u(0) = (p_.g - 100.0 * e.z() - 30.0 * x.v.z() - 50.0 * z) / std::max(x.R(2, 2), 0.2);
    // attitude: turn the body axis b3 towards e3, damp the rates; lateral position is not held
    const Vec3 err = x.R.transpose() * x.R.col(2).cross(Vec3::UnitZ());
    out.u.tail<3>() = 2e-6 * err - 1e-7 * x.omega;
    out.z_dot = e.z();
    return out;
  }
  std::string name() const override { return "hover PID"; }

 private:
  VehicleParams p_;
};

}  // namespace

int main() {
  const VehicleParams plant = VehicleParams::robobee();
  SimulationOptions options;
  options.t_final = 8.0;
  options.output_dt = 0.01;
  const Simulator sim(plant, PluginController(std::make_shared<HoverPid>(plant)), SetPoint{Vec3(0.0, 0.0, 0.3)},
                      options);
  State x0;
  x0.r = Vec3(0.0, 0.0, 0.28);
  x0.R = axis_angle(Vec3::UnitX(), M_PI / 6);
  const SimulationResult r = sim.run(x0, 0.0);
  const State& x = r.state(r.size() - 1);
  const double tilt = tilt_angle(x.R) * 180.0 / M_PI;
  std::printf("%s: success %d, %zu outputs, CVODE steps %ld; at %.1f s: altitude %.5f m, tilt %.3g deg\n",
              sim.controller_name().c_str(), r.success ? 1 : 0, r.size(), r.stats.steps, r.t[r.size() - 1], x.r.z(),
              tilt);
  if (!(r.success && std::abs(x.r.z() - 0.3) < 1e-3 && tilt < 1.0)) return 1;
  std::printf("user controller ok\n");
  return 0;
}
