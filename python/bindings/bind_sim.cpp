#include <optional>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind_plugins.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "enums.hpp"
#include "fields_binding.hpp"
#include "vcpflight/scenarios.hpp"
#include "vcpflight/simulator.hpp"
#include "vcpflight/trajectory.hpp"
#include "vcpflight/validation.hpp"

namespace vcpflight::bindings {

namespace {

// Rows of a vector of fixed-size Eigen objects as an (n, rows[, cols]) float64 array.
template <class T, class F>
py::array_t<double> stack(const std::vector<T>& items, std::vector<py::ssize_t> inner, F get) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(items.size())};
  shape.insert(shape.end(), inner.begin(), inner.end());
  py::array_t<double> out(shape);
  double* d = out.mutable_data();
  py::ssize_t per = 1;
  for (auto s : inner) per *= s;
  for (std::size_t i = 0; i < items.size(); ++i) get(items[i], d + i * per);
  return out;
}
template <int R, int C>
void copy_row_major(const Eigen::Matrix<double, R, C>& m, double* d) {
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) d[i * C + j] = m(i, j);
}
py::array_t<double> vector_of(const std::vector<double>& v) { return py::array_t<double>(v.size(), v.data()); }

void bind_references(py::module_& m) {
  py::class_<SetPoint>(m, "SetPoint", "phi(t) = phi0, a constant VCP set point [m].")
      .def(py::init([](ArrayLike phi0) {
             SetPoint s;
             if (!phi0.is_none()) s.phi0 = to_vec3(phi0, "phi0");
             s.validate();
             return s;
           }),
           py::arg("phi0") = py::none())
      .def_readonly("phi0", &SetPoint::phi0)
      .def("at", &SetPoint::at, py::arg("t"), "The Reference at time t [s].")
      .def("__repr__", &SetPoint::repr)
      .def(py::pickle([](const SetPoint& s) { return py::make_tuple(s.phi0); },
                      [](const py::tuple& t) {
                        SetPoint s;
                        s.phi0 = t[0].cast<Vec3>();
                        return s;
                      }));
  const Lissajous d;
  // The (35)-(37) parameters of a curve of that form (Lissajous::is_paper_form), else ValueError.
  auto paper_field = [](double (*get)(const Lissajous&)) {
    return [get](const Lissajous& l) {
      if (!l.is_paper_form())
        throw InvalidArgument(
            "this Lissajous is not of the form (35)-(37) (x and y amplitudes equal, no z motion, "
            "zero y and z phases), got " +
            l.repr() + "; read amplitude, multiple, phase, centre");
      return get(l);
    };
  };
  py::class_<Lissajous>(
      m, "Lissajous",
      "The general Lissajous curve phi_i = centre_i + amplitude_i cos(multiple_i w t + phase_i),\n"
      "i = x, y, z, w = 2 pi / period (a sine is the cosine with phase -pi/2).\n"
      "Lissajous(r_d=, a=, b=, period=, delta=, x0=, y0=, z=) is Eqs. (35)-(37):\n"
      "phi = (x0 + r_d cos(a w t + delta), y0 + r_d cos(b w t), z); its defaults are the paper's\n"
      "r_d = 0.1 m, a = 2, b = 3, period = 1 s, z = 0.3 m, and delta = pi/2 (not given in the paper;\n"
      "the authors' code's value). Lissajous.general(...) gives any other curve.")
      .def(py::init([](double r_d, double a, double b, double period, double delta, double x0, double y0, double z) {
             Lissajous l = Lissajous::paper(r_d, a, b, period, delta, x0, y0, z);
             l.validate();
             return l;
           }),
           py::kw_only(), py::arg("r_d") = d.amplitude.x(), py::arg("a") = d.multiple.x(),
           py::arg("b") = d.multiple.y(), py::arg("period") = d.period, py::arg("delta") = d.phase.x(),
           py::arg("x0") = d.centre.x(), py::arg("y0") = d.centre.y(), py::arg("z") = d.centre.z(),
           "Eqs. (35)-(37): r_d [m] >= 0, a, b [-], period [s] > 0, delta [rad], x0, y0, z [m].")
      .def_static(
          "general",
          [](ArrayLike amplitude, ArrayLike multiple, ArrayLike phase, ArrayLike centre, double period) {
            Lissajous l;
            l.amplitude = to_vec3(amplitude, "amplitude");
            l.multiple = to_vec3(multiple, "multiple");
            l.phase = phase.is_none() ? Vec3::Zero().eval() : to_vec3(phase, "phase");
            l.centre = centre.is_none() ? Vec3::Zero().eval() : to_vec3(centre, "centre");
            l.period = period;
            l.validate();
            return l;
          },
          py::kw_only(), py::arg("amplitude"), py::arg("multiple"), py::arg("phase") = py::none(),
          py::arg("centre") = py::none(), py::arg("period") = 1.0,
          "phi_i = centre_i + amplitude_i cos(multiple_i 2 pi t / period + phase_i): amplitude (3,) [m] >= 0,\n"
          "multiple (3,) [-], phase (3,) [rad] (default 0), centre (3,) [m] (default 0), period [s] > 0.")
      .def_readonly("amplitude", &Lissajous::amplitude)
      .def_readonly("multiple", &Lissajous::multiple)
      .def_readonly("phase", &Lissajous::phase)
      .def_readonly("centre", &Lissajous::centre)
      .def_readonly("period", &Lissajous::period)
      .def_property_readonly("is_paper_form", &Lissajous::is_paper_form)
      .def_property_readonly("r_d", paper_field([](const Lissajous& l) { return l.amplitude.x(); }))
      .def_property_readonly("a", paper_field([](const Lissajous& l) { return l.multiple.x(); }))
      .def_property_readonly("b", paper_field([](const Lissajous& l) { return l.multiple.y(); }))
      .def_property_readonly("delta", paper_field([](const Lissajous& l) { return l.phase.x(); }))
      .def_property_readonly("x0", paper_field([](const Lissajous& l) { return l.centre.x(); }))
      .def_property_readonly("y0", paper_field([](const Lissajous& l) { return l.centre.y(); }))
      .def_property_readonly("z", paper_field([](const Lissajous& l) { return l.centre.z(); }))
      .def("at", &Lissajous::at, py::arg("t"), "The Reference (phi, phi_dot, phi_ddot) at time t [s].")
      .def("__repr__", &Lissajous::repr)
      .def(py::pickle(
          [](const Lissajous& l) { return py::make_tuple(l.amplitude, l.multiple, l.phase, l.centre, l.period); },
          [](const py::tuple& t) {
            Lissajous l;
            l.amplitude = t[0].cast<Vec3>();
            l.multiple = t[1].cast<Vec3>();
            l.phase = t[2].cast<Vec3>();
            l.centre = t[3].cast<Vec3>();
            l.period = t[4].cast<double>();
            l.validate();
            return l;
          }));
  py::class_<SampledReference>(
      m, "SampledReference",
      "A reference from samples (t_i, phi_i), interpolated by the not-a-knot cubic spline\n"
      "(as scipy.interpolate.CubicSpline): phi, phi_dot, phi_ddot continuous. Outside [t_0, t_n-1]\n"
      "it holds the end sample with zero derivatives.")
      .def(py::init([](ArrayLike t, ArrayLike phi) {
             return SampledReference(to_vector(t, "t"), to_vec3_rows(phi, "phi"));
           }),
           py::arg("t"), py::arg("phi"), "t: (n,) strictly increasing [s], n >= 2; phi: (n, 3) [m].")
      .def_property_readonly("t", [](const SampledReference& s) { return vector_of(s.times()); })
      .def_property_readonly("phi",
                             [](const SampledReference& s) {
                               return stack(s.samples(), {3},
                                            [](const Vec3& v, double* o) { copy_row_major<3, 1>(v, o); });
                             })
      .def("at", &SampledReference::at, py::arg("t"), "The Reference at time t [s].")
      .def("__repr__", &SampledReference::repr);
}

ReferenceTrajectory to_reference(py::handle obj) {
  if (obj.is_none()) return SetPoint();
  if (py::isinstance<SetPoint>(obj)) return obj.cast<SetPoint>();
  if (py::isinstance<Lissajous>(obj)) return obj.cast<Lissajous>();
  if (py::isinstance<SampledReference>(obj)) return obj.cast<SampledReference>();
  throw py::type_error("reference must be a SetPoint, Lissajous or SampledReference, got an object of type " +
                       std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
}

py::object reference_object(const ReferenceTrajectory& r) {
  return std::visit([](const auto& v) { return py::cast(v); }, r);
}

void bind_limits(py::module_& m) {
  py::class_<InputLimits> limits(
      m, "InputLimits",
      "Actuator limits applied to the controller's input before the plant (default: none, as\n"
      "in the paper). InputLimits.authors_code(): T in [0, 40] m/s^2, |tau_1|, |tau_2| <= 2e-6 N m.");
  def_fields(limits)
      .def_static("authors_code", &InputLimits::authors_code)
      .def_property_readonly("active", &InputLimits::active)
      .def(
          "apply", [](const InputLimits& l, ArrayLike u) { return Input(l.apply(to_vec4(u, "u"))); }, py::arg("u"),
          "u clipped to the limits.");
}

namespace {
// A read-only NumPy view of n rows of row-major storage (each row of shape `row`), kept alive by
// the result object `owner`: no copy per property access.
py::array result_view(const py::object& owner, const double* data, Eigen::Index n, std::vector<py::ssize_t> row) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(n)};
  shape.insert(shape.end(), row.begin(), row.end());
  std::vector<py::ssize_t> strides(shape.size(), static_cast<py::ssize_t>(sizeof(double)));
  for (std::size_t i = shape.size() - 1; i > 0; --i) strides[i - 1] = strides[i] * std::max<py::ssize_t>(shape[i], 1);
  static const double kEmpty = 0.0;  // a valid pointer for 0 rows (NumPy then owns nothing)
  py::array a(py::dtype::of<double>(), shape, strides, n > 0 ? data : &kEmpty, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<SimulationOptions> options(m, "SimulationOptions",
                                        "Options of a closed-loop simulation (SI units; immutable, use replace()).");
  def_fields(options).def(
      "resolved_output_times", [](const SimulationOptions& o) { return vector_of(o.resolved_output_times()); },
      "The output times these options ask for (output_times, or 0, output_dt, ..., t_final) [s].");

  py::class_<SimulationResult>(
      m, "SimulationResult",
      "A simulated trajectory (one row per output time) and how the run ended.\n"
      "On failure the arrays hold every output reached and, last, the state where CVODE stopped.")
      .def_property_readonly(
          "t",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.t.data(), r.t.rows(), {});
          },
          "(n,) [s] (a read-only view)")
      .def_property_readonly(
          "r",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.r.data(), r.r.rows(), {3});
          },
          "(n, 3) CoM position [m] (a read-only view)")
      .def_property_readonly(
          "R",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.R.data(), r.R.rows(), {3, 3});
          },
          "(n, 3, 3) attitude (exact rotations) (a read-only view)")
      .def_property_readonly(
          "v",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.v.data(), r.v.rows(), {3});
          },
          "(n, 3) CoM velocity [m/s] (a read-only view)")
      .def_property_readonly(
          "omega",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.omega.data(), r.omega.rows(), {3});
          },
          "(n, 3) body angular velocity [rad/s] (a read-only view)")
      .def_property_readonly(
          "b_hat",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.b_hat.data(), r.b_hat.rows(), {});
          },
          "(n,) [N s/m] (a read-only view)")
      .def_property_readonly(
          "z",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.z.data(), r.z.rows(), {r.z.cols()});
          },
          "(n, m) the controller's internal state (b_hat alone for a VCP controller; the adaptive cascade's\n"
          "(d_1, d_2 [N m], a_z [m/s^2])) (a read-only view)")
      .def_property_readonly(
          "u",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.u.data(), r.u.rows(), {4});
          },
          "(n, 4) input (T [m/s^2], tau [N m]) (a read-only view)")
      .def_property_readonly(
          "phi",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.phi.data(), r.phi.rows(), {3});
          },
          "(n, 3) reference [m] (a read-only view)")
      .def_property_readonly(
          "phi_dot",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.phi_dot.data(), r.phi_dot.rows(), {3});
          },
          "(n, 3) [m/s] (a read-only view)")
      .def_property_readonly(
          "phi_ddot",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.phi_ddot.data(), r.phi_ddot.rows(), {3});
          },
          "(n, 3) [m/s^2] (a read-only view)")
      .def_property_readonly(
          "xi",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.xi.data(), r.xi.rows(), {6});
          },
          "(n, 6) VCP error (eta1 - phi, eta2 - phi_dot) (a read-only view)")
      .def_property_readonly(
          "V",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.V.data(), r.V.rows(), {});
          },
          "(n,) Lyapunov function (23) (a read-only view)")
      .def_property_readonly(
          "r_est",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.r_est.data(), r.r_est.rows(), {3});
          },
          "(n, 3) position the controller used [m] (held value; (0, 3) when sensing is off) (a read-only view)")
      .def_property_readonly(
          "R_est",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.R_est.data(), r.R_est.rows(), {3, 3});
          },
          "(n, 3, 3) attitude the controller used ((0, 3, 3) when sensing is off) (a read-only view)")
      .def_property_readonly(
          "v_est",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.v_est.data(), r.v_est.rows(), {3});
          },
          "(n, 3) velocity the controller used [m/s] ((0, 3) when sensing is off) (a read-only view)")
      .def_property_readonly(
          "omega_est",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.omega_est.data(), r.omega_est.rows(), {3});
          },
          "(n, 3) body angular velocity the controller used [rad/s] ((0, 3) when sensing is off) (a read-only view)")
      .def_property_readonly(
          "wind",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.wind.data(), r.wind.rows(), {3});
          },
          "(n, 3) wind velocity at the vehicle [m/s], world frame ((0, 3) when options.wind is not active) (a "
          "read-only view)")
      .def_property_readonly(
          "quaternion_norm",
          [](py::object self) {
            const auto& r = self.cast<const SimulationResult&>();
            return result_view(self, r.quaternion_norm.data(), r.quaternion_norm.rows(), {});
          },
          "(n,) norm of the integrated quaternion before normalisation (a read-only view)")
      .def_readonly("success", &SimulationResult::success)
      .def_readonly("message", &SimulationResult::message)
      .def_readonly("flag_name", &SimulationResult::flag_name)
      .def_readonly("flag", &SimulationResult::flag)
      .def_readonly("t_end", &SimulationResult::t_end)
      .def_property_readonly(
          "stats",
          [](const SimulationResult& r) -> py::typing::Dict<py::str, py::float_> {
            py::dict s;
            s["steps"] = r.stats.steps;
            s["rhs_evaluations"] = r.stats.rhs_evaluations;
            s["error_test_failures"] = r.stats.error_test_failures;
            s["nonlinear_iterations"] = r.stats.nonlinear_iterations;
            s["nonlinear_convergence_failures"] = r.stats.nonlinear_convergence_failures;
            s["jacobian_evaluations"] = r.stats.jacobian_evaluations;
            s["reinitialisations"] = r.stats.reinitialisations;
            s["projection_events"] = r.stats.projection_events;
            s["last_step"] = r.stats.last_step;
            s["wall_time"] = r.stats.wall_time;
            return s;
          },
          "CVODE's counters and the wall time [s]")
      .def("__len__", [](const SimulationResult& r) { return r.size(); })
      .def("__repr__", [](const SimulationResult& r) {
        return "SimulationResult(n=" + std::to_string(r.size()) + ", t_end=" + format_double(r.t_end) +
               ", success=" + (r.success ? "True" : "False") + (r.success ? "" : ", message='" + r.message + "'") +
               ", steps=" + std::to_string(r.stats.steps) + ")";
      });

  py::class_<Simulator>(m, "Simulator",
                        "Closed-loop simulation with SUNDIALS CVODE of the plant (1)-(6) (true parameters) and a VCP\n"
                        "controller following a reference. The attitude is integrated as a unit quaternion.")
      .def(py::init([](const VehicleParams& plant, const VcpController& controller, EnumArg<ControllerKind> kind,
                       ReferenceLike reference, const SimulationOptions* options) {
             return Simulator(plant, controller, vcp_kind(kind, "kind"), to_reference(reference),
                              options ? *options : SimulationOptions());
           }),
           py::arg("plant"), py::arg("controller"),
           py::arg_v("kind", ControllerKind::Adaptive, "ControllerKind.adaptive"), py::arg("reference") = py::none(),
           py::arg("options") = nullptr,
           "plant: the true vehicle; controller: a VcpController (its params are its model of the vehicle);\n"
           "kind: 'adaptive' (Eqs. (30)/(33) with (31)) or 'pfl' (Eq. (15)/(33) with the model's b_w);\n"
           "reference: SetPoint (default: the origin), Lissajous or SampledReference; options: SimulationOptions.")
      .def(py::init([](const VehicleParams& plant, py::handle controller, ReferenceLike reference,
                       const SimulationOptions* options) {
             return Simulator(plant, to_plugin(controller), to_reference(reference),
                              options ? *options : SimulationOptions());
           }),
           py::arg("plant"), py::arg("controller"), py::arg("reference") = py::none(), py::arg("options") = nullptr,
           "A plug-in controller (kind 'plugin'): a GeometricController, a CascadeController, an\n"
           "AdaptiveCascadeController (its estimates are the result's z) or a vcpflight.Controller (Python;\n"
           "its internal state z is the result's b_hat). The result's xi and V\n"
           "are those of the VCP with the default Gains (alpha = 3) of the plant.")
      .def(
          "run",
          [](const Simulator& s, const State& x0, std::optional<double> b_hat0, std::optional<std::uint64_t> seed) {
            const double b = b_hat0 ? *b_hat0 : s.controller().gains().b_lower;
            SimulationResult r;
            {
              py::gil_scoped_release release;
              r = s.run(x0, b, seed);
            }
            raise_pending(s);
            return r;
          },
          py::arg("x0"), py::arg("b_hat0") = py::none(), py::arg("seed") = py::none(),
          "Simulate from x0 with the initial estimate b_hat0 [N s/m] (default: the lower end of I_b;\n"
          "ignored by 'pfl'). seed (int >= 0): replaces options.sensing.seed by sample_seed(seed, 1) and\n"
          "options.wind.seed by sample_seed(seed, 2). Integrator failures are reported in the result, never\n"
          "raised. The GIL is released while it runs.")
      .def(
          "rhs",
          [](const Simulator& s, double t, ArrayLike y) {
            const Simulator::Vector yy = to_fixed<Simulator::kDim, 1>(y, "y");
            require_finite(yy, "y");
            return Simulator::Vector(s.rhs(t, yy));
          },
          py::arg("t"), py::arg("y"),
          "The closed-loop right-hand side dy/dt of continuous mode, y = (r, q, v, omega, b_hat) (14,).")
      .def(
          "control",
          [](const Simulator& s, double t, const State& x, double b_hat) {
            x.validate("x");
            require_positive(b_hat, "b_hat");
            return s.control(t, x, b_hat);
          },
          py::arg("t"), py::arg("x"), py::arg("b_hat"), "The control law as the simulator applies it.")
      .def_static(
          "pack", [](const State& x, double b_hat) { return Simulator::Vector(Simulator::pack(x, b_hat)); },
          py::arg("x"), py::arg("b_hat"), "y = (r, q, v, omega, b_hat) of a state (q = (w, x, y, z), w >= 0).")
      .def_static(
          "unpack",
          [](ArrayLike y) {
            const Simulator::Vector yy = to_fixed<Simulator::kDim, 1>(y, "y");
            require_finite(yy, "y");
            double b = 0.0;
            const State x = Simulator::unpack(yy, &b);
            return py::make_tuple(x, b);
          },
          py::arg("y"), "(State, b_hat) of y (R from the normalised quaternion).")
      .def_property_readonly("plant", &Simulator::plant)
      .def_property_readonly("controller", &Simulator::controller)
      .def_property_readonly("kind", &Simulator::kind)
      .def_property_readonly("controller_name", &Simulator::controller_name,
                             "'pfl', 'adaptive', 'geometric', 'cascade', 'cascade_adaptive' or a Python controller's "
                             "class name")
      .def_property_readonly("internal_dim", &Simulator::internal_dim,
                             "m, the entries of the controller's internal state z (the result's z columns)")
      .def_property_readonly("reference",
                             [](const Simulator& s) -> ReferenceLike { return reference_object(s.reference()); })
      .def_property_readonly("options", &Simulator::options)
      .def("__repr__", [](const Simulator& s) {
        return "Simulator(kind='" + std::string(enum_name(s.kind())) + "'" +
               (s.plugin() ? ", controller='" + s.controller_name() + "'" : std::string()) +
               ", reference=" + repr(s.reference()) + ", options=" + fields_repr(s.options()) + ")";
      });

  py::class_<PaperScenario>(m, "PaperScenario",
                            "The paper's section 7.2 scenario: RoboBee, the paper's gains with k_c, the Lissajous\n"
                            "reference (35)-(37), r(0) = (0, 0, 0.05), R(0) = rotation of pi/4 about x, 10 s.")
      .def_static("make", &PaperScenario::make, py::arg("k_c") = 0.0,
                  "The scenario with the k_c shift of section 7.1 (the paper runs 0 and 3).")
      .def_readonly("plant", &PaperScenario::plant)
      .def_readonly("gains", &PaperScenario::gains)
      .def_readonly("reference", &PaperScenario::reference)
      .def_readonly("options", &PaperScenario::options)
      .def_readonly("x0", &PaperScenario::x0)
      .def_readonly("b_hat0", &PaperScenario::b_hat0)
      .def("simulator", &PaperScenario::simulator, "The Simulator of this scenario (adaptive controller).")
      .def("run", &PaperScenario::run, py::call_guard<py::gil_scoped_release>(),
           "Runs the scenario from x0 with b_hat0 and returns the SimulationResult.")
      .def("__repr__", [](const PaperScenario& s) {
        return "PaperScenario(k_c=" + format_double(s.gains.k_c) + ", b_hat0=" + format_double(s.b_hat0) +
               ", t_final=" + format_double(s.options.t_final) +
               ", reference=" + std::string(py::repr(py::cast(s.reference))) + ")";
      });
}

}  // namespace

void bind_sim(py::module_& m) {
  bind_references(m);
  bind_limits(m);
  bind_simulation(m);
}

}  // namespace vcpflight::bindings
