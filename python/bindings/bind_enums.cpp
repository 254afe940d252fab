// The library's enums as py::enum_ (enums.hpp: one name <-> value table each; every enum
// argument also takes the name). Bound first: the value types' defaults are enum values.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "enums.hpp"

namespace vcpflight::bindings {

void bind_enums(py::module_& m) {
  bind_enum<Method>(m,
                    "The integrator: CVODE's linear multistep families or ARKODE's explicit Runge-Kutta (or its name).",
                    {"Adams-Moulton with fixed-point iteration (non-stiff; the default)",
                     "BDF with Newton iteration and a dense difference-quotient Jacobian (stiff)",
                     "explicit Runge-Kutta, ARKODE ERKStep, Dormand-Prince 7-4-5 (non-stiff; cheaper restarts, "
                     "for sampled mode)"});
  bind_enum<ControlMode>(m, "How the controller is evaluated (or its name).",
                         {"the control law inside the right-hand side",
                          "zero-order hold at sample_rate, CVODE re-initialised at each sample"});
  bind_enum<ControllerKind>(m, "Which control law closes the loop (or its name).",
                            {"Eq. (15) (and (33)) with the controller model's b_w",
                             "Eq. (30)/(33) with the adaptation law (31) and projection onto I_b",
                             "a plug-in controller (a baseline or a user controller)"});
  bind_enum<GustShape>(m, "The shape of a discrete gust (or its name).",
                       {"no gust", "v = amplitude for t >= t_start",
                        "v = amplitude (1 - cos(pi (t - t_start) / duration)) / 2 over [t_start, t_start + duration]"});
  bind_enum<AdaptationModification>(m, "Which modification of (31) (or its name).",
                                    {"(31) as in the paper", "no adaptation while |xi_1| <= dead_zone",
                                     "leakage sigma (b_hat - b_0)", "leakage sigma_e |xi_1| (b_hat - b_0)"});
  bind_enum<StateSampling>(m, "What state the flapping controller reads at an update (or its name).",
                           {"x(t_k), the instantaneous state at stroke reversal",
                            "the mean of the state over the last update interval, advanced half an interval"});
  py::module_ a = analysis_submodule(m);  // the stability analysis' enums live with it
  bind_enum<EquilibriumSet>(a, "The equilibrium sets of section 5.2 (or their names).",
                            {"M_up (21): e3^T R^T e3 = 1", "M_inv (22): e3^T R^T e3 = -1"});
  bind_enum<TangentCoordinates>(a, "Perturbation coordinates, R = R_e exp(hat(delta_theta)) in both (or their names).",
                                {"(eta1, eta2, delta_theta, omega) - x_e: the coordinates (9)",
                                 "(r, delta_theta, v, omega) - x_e: those of (1)-(4)"});
}

}  // namespace vcpflight::bindings
