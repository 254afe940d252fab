// Fuzz target: the closed-loop simulator (CVODE, continuous and sampled control, the hybrid
// projection of (31), the divergence root, actuator limits).
//
// The Simulator constructor must accept exactly the valid (plant, reference, options) and run()
// exactly the valid (x0, b_hat0), naming a bad argument otherwise; with valid arguments run()
// never throws (integrator failures are reported in the result). Whatever it returns must be
// coherent: output times increasing and, on success, exactly the requested ones; every output
// finite, R a rotation to 1e-12, b_hat inside I_b for the adaptive controller; on failure a
// message, SUNDIALS' flag name and the time reached. Runs are kept short (t_final <= 0.05 s,
// at most ~1000 outputs plus samples, max_steps <= 500 per output) so that an execution takes
// milliseconds; options outside that are only validated.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_common.hpp"

using namespace vcpflight;
using namespace vcpflight::fuzz;

namespace {

const std::array<VcpController, 2>& controllers() {
  static const std::array<VcpController, 2> c{VcpController(VehicleParams::robobee(), Gains::paper(0.0)),
                                              VcpController(VehicleParams::robobee(), Gains::paper(3.0))};
  return c;
}

struct ReferenceTrajectoryCase {
  ReferenceTrajectory ref;
  Expect expect;
  bool sane = true;
};

ReferenceTrajectoryCase read_reference_trajectory(Bytes& in) {
  ReferenceTrajectoryCase c;
  if (in.flag(false)) {
    SetPoint s;
    s.phi0 = read_vec3(in, 1.0, Vec3::Zero());
    c.expect.add(finite(s.phi0), "set_point.phi0");
    c.sane = bounded(s.phi0, 10.0);
    c.ref = s;
    return c;
  }
  Lissajous l;
  if (in.flag(false)) {
    for (int i = 0; i < 3; ++i) {
      l.amplitude[i] = in.real(0.0, 0.2, l.amplitude[i]);
      l.multiple[i] = in.real(-4.0, 4.0, l.multiple[i]);
      l.phase[i] = in.real(-4.0, 4.0, l.phase[i]);
      l.centre[i] = in.real(-1.0, 1.0, l.centre[i]);
    }
    l.period = in.real(0.1, 10.0, l.period);
  }
  Verdict amplitude = finite(l.amplitude);
  if (amplitude == Verdict::valid && (l.amplitude.array() < 0.0).any()) amplitude = Verdict::invalid;
  c.expect.add(amplitude, "lissajous.amplitude");
  c.expect.add(finite(l.multiple), "lissajous.multiple");
  c.expect.add(finite(l.phase), "lissajous.phase");
  c.expect.add(finite(l.centre), "lissajous.centre");
  c.expect.add(positive(l.period), "lissajous.period");
  c.sane = bounded(l.amplitude, 1.0) && bounded(l.multiple, 10.0) && l.period >= 0.01 && l.period <= 1e3 &&
           bounded(l.phase, 10.0) && bounded(l.centre, 10.0);
  c.ref = l;
  return c;
}

struct OptionsCase {
  SimulationOptions o;
  Expect expect;
  bool runnable = false;  // valid and cheap enough to integrate here
};

// The rules of SimulationOptions::validate and InputLimits::validate, restated.
OptionsCase read_options(Bytes& in) {
  OptionsCase c;
  SimulationOptions& o = c.o;
  o.t_final = in.real(1e-3, 0.05, 0.02);
  o.output_dt = in.real(1e-4, 0.05, 1e-3);
  if (in.flag(false)) {
    const int n = in.pick(0, 6, 3);
    for (int i = 0; i < n; ++i) o.output_times.push_back(in.real(0.0, 0.05, 0.005 * (i + 1)));
  }
  o.method = in.flag(false) ? Method::Bdf : Method::Adams;
  o.rtol = in.real(1e-10, 1e-3, 1e-8);
  o.atol = in.real(1e-12, 1e-6, 1e-10);
  o.atol_b_hat = in.real(1e-16, 1e-10, 1e-14);
  o.max_steps = in.pick(-2, 500, 500);
  o.max_step = in.real(0.0, 1e-2, 0.0);
  o.mode = in.flag(false) ? ControlMode::Sampled : ControlMode::Continuous;
  o.sample_rate = in.real(100.0, 2e4, 1e4);
  o.divergence_limit = in.real(0.1, 1e4, 1e4);
  if (in.flag(false)) {
    if (in.flag(false)) {
      o.limits = InputLimits::authors_code();
    } else {
      o.limits.thrust_min = in.real(-50.0, 20.0, o.limits.thrust_min);
      o.limits.thrust_max = in.real(0.0, 100.0, o.limits.thrust_max);
      o.limits.torque_max = in.real(1e-7, 1e-4, o.limits.torque_max);
      o.limits.yaw_torque_max = in.real(1e-7, 1e-4, o.limits.yaw_torque_max);
    }
  }
  const InputLimits& l = o.limits;
  Expect& e = c.expect;
  if (std::isnan(l.thrust_min) || std::isnan(l.thrust_max) || !(l.thrust_min < l.thrust_max) ||
      l.thrust_min == INFINITY || l.thrust_max == -INFINITY)
    e.add(Verdict::invalid, "options.limits");
  e.add(l.torque_max > 0.0 ? Verdict::valid : Verdict::invalid, "options.limits.torque_max");
  e.add(l.yaw_torque_max > 0.0 ? Verdict::valid : Verdict::invalid, "options.limits.yaw_torque_max");
  e.add(positive(o.t_final), "options.t_final");
  e.add(positive(o.output_dt), "options.output_dt");
  e.add(positive(o.rtol), "options.rtol");
  e.add(positive(o.atol), "options.atol");
  e.add(positive(o.atol_b_hat), "options.atol_b_hat");
  e.add(o.max_steps > 0 ? Verdict::valid : Verdict::invalid, "options.max_steps");
  e.add(o.max_step == 0.0 || (std::isfinite(o.max_step) && o.max_step >= 1e-12) ? Verdict::valid : Verdict::invalid,
        "options.max_step");
  e.add(positive(o.sample_rate), "options.sample_rate");
  if (o.output_times.empty() && positive(o.t_final) == Verdict::valid && positive(o.output_dt) == Verdict::valid) {
    const double outputs = o.t_final / o.output_dt;  // at most 1e7 (rounding decides within 1 %)
    e.add(outputs > 1.01e7   ? Verdict::invalid
          : outputs > 0.99e7 ? Verdict::either
                             : Verdict::valid,
          "options.output_dt");
  }
  e.add(o.divergence_limit > 0.0 ? Verdict::valid : Verdict::invalid, "options.divergence_limit");
  for (std::size_t i = 0; i < o.output_times.size(); ++i) {
    const double t = o.output_times[i];
    if (!(std::isfinite(t) && t >= 0.0 && t <= o.t_final) || (i > 0 && !(t > o.output_times[i - 1])))
      e.add(Verdict::invalid, "options.output_times");
  }
  if (e.verdict == Verdict::valid) {
    const double outputs = o.output_times.empty() ? o.t_final / o.output_dt : 0.0;
    const double samples = o.mode == ControlMode::Sampled ? o.t_final * o.sample_rate : 0.0;
    c.runnable = o.t_final <= 0.05 && outputs + samples <= 1000.0 && o.max_steps <= 500;
  }
  return c;
}

bool is_rotation(const Mat3& R) {
  return (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() <= 1e-12 &&
         std::abs(R.determinant() - 1.0) <= 1e-12;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  const VcpController& controller = controllers()[in.byte(1) % 2];
  const Gains& g = controller.gains();
  const ControllerKind kind = in.flag(true) ? ControllerKind::Adaptive : ControllerKind::Pfl;
  // the plant: the controller's model, or another vehicle (a model mismatch)
  ParamsCase plant;
  plant.p = VehicleParams::robobee();
  if (in.flag(false)) plant = read_params(in);
  const ReferenceTrajectoryCase ref = read_reference_trajectory(in);
  const OptionsCase opt = read_options(in);
  StateCase x0 = read_state(in, "x0");
  const double b_hat0 = in.real(0.5 * g.b_lower, 1.5 * g.b_upper, g.b_lower);

  Expect e = plant.expect;
  e.add(ref.expect);
  e.add(opt.expect);
  std::optional<Simulator> sim;
  if (!outcome(e, "Simulator", [&] { sim.emplace(plant.p, controller, kind, ref.ref, opt.o); })) return 0;

  Expect er = x0.expect;
  if (kind == ControllerKind::Adaptive)
    er.add(positive(b_hat0) == Verdict::valid && b_hat0 >= g.b_lower && b_hat0 <= g.b_upper ? Verdict::valid
                                                                                            : Verdict::invalid,
           "b_hat0");
  // an invalid (x0, b_hat0) is refused before any integration, so it is always cheap to try
  if (!opt.runnable && er.verdict != Verdict::invalid) return 0;
  SimulationResult res;
  if (!outcome(er, "Simulator::run", [&] { res = sim->run(x0.x, b_hat0); })) return 0;

  const WithContext context([&] {
    return describe_fields(sim->plant()) + " " + describe(sim->reference()) +
           " t_final=" + format_double(opt.o.t_final) +
           " mode=" + (opt.o.mode == ControlMode::Sampled ? "sampled" : "continuous") + " " + describe(x0.x) +
           " b_hat0=" + format_double(b_hat0) + " -> " + (res.success ? "success" : res.message);
  });
  const std::size_t n = res.size();
  const Eigen::Index rows = res.t.size();
  const bool sane = plant.sane && ref.sane && x0.sane;
  for_each_array(res, [&](const auto& entry, const auto& a) {
    const bool has_rows = entry.rows == ResultRows::Always ||
                          (entry.rows == ResultRows::Sensing && opt.o.sensing.enabled) ||
                          (entry.rows == ResultRows::Wind && opt.o.wind.active());
    FUZZ_CHECK(a.rows() == (has_rows ? rows : 0), std::string("result.") + entry.name + " has " +
                                                      std::to_string(a.rows()) + " rows, t has " +
                                                      std::to_string(rows));
  });
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    FUZZ_CHECK(std::isfinite(res.t[k]) && res.t[k] >= 0.0 && res.t[k] <= opt.o.t_final,
               "output time " + std::to_string(i));
    if (i > 0) FUZZ_CHECK(res.t[k] > res.t[k - 1], "output times not increasing at " + std::to_string(i));
    const State x = res.state(i);
    FUZZ_CHECK(x.r.allFinite() && x.v.allFinite() && x.omega.allFinite(), "non-finite state at " + std::to_string(i));
    FUZZ_CHECK(is_rotation(x.R), "R is not a rotation to 1e-12 at output " + std::to_string(i) +
                                     " (t = " + format_double(res.t[k]) + "): " + format_matrix(x.R) +
                                     ", |q| = " + format_double(res.quaternion_norm[k]));
    const Input u = res.input(i);
    // the outputs computed from the state (u, xi, V) may overflow for absurd magnitudes only
    if (sane)
      FUZZ_CHECK(std::isfinite(res.b_hat[k]) && u.allFinite() && res.xi_at(i).allFinite() && std::isfinite(res.V[k]) &&
                     std::isfinite(res.quaternion_norm[k]),
                 "non-finite output at " + std::to_string(i));
    if (kind == ControllerKind::Adaptive)
      FUZZ_CHECK(res.b_hat[k] >= g.b_lower && res.b_hat[k] <= g.b_upper, "b_hat outside I_b at " + std::to_string(i));
    if (opt.o.limits.active() && u.allFinite()) {  // NaN (from an absurd reference) passes clamping
      FUZZ_CHECK(u(0) >= opt.o.limits.thrust_min && u(0) <= opt.o.limits.thrust_max &&
                     std::abs(u(1)) <= opt.o.limits.torque_max && std::abs(u(2)) <= opt.o.limits.torque_max &&
                     std::abs(u(3)) <= opt.o.limits.yaw_torque_max,
                 "the input breaks options.limits at " + std::to_string(i));
    }
  }
  const std::vector<double> asked = opt.o.resolved_output_times();
  if (res.success) {
    FUZZ_CHECK(n == asked.size() && std::equal(asked.begin(), asked.end(), res.t.data()),
               "a successful run did not return exactly the requested output times");
    FUZZ_CHECK(res.message.empty() && res.flag == 0, "success with a message or a flag");
  } else {
    FUZZ_CHECK(!res.message.empty() && !res.flag_name.empty() && res.flag != 0, "a failure without message or flag");
    // every output before the failure is one that was asked for, and the time reached is the last
    for (std::size_t i = 0; i + 1 < n; ++i)
      FUZZ_CHECK(res.t[static_cast<Eigen::Index>(i)] == asked[i],
                 "output " + std::to_string(i) + " before the failure");
  }
  // outputs after t = 0 come from steps of nonzero size (CVODE once returned them after an
  // initial step that underflowed to 0)
  if (n >= 2)
    FUZZ_CHECK(res.stats.steps > 0 && res.stats.last_step > 0.0, "outputs after t = 0 without a step of size > 0");
  return 0;
}
