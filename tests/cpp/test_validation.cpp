// The messages of the argument checks: they name the argument, the value and the rule.
#include <gtest/gtest.h>

#include "test_util.hpp"

using namespace vcpflight;

namespace {
template <class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no exception)";
}
}  // namespace

TEST(Validation, ParamsNameTheFieldValueAndRule) {
  VehicleParams p;
  p.b_w = -1e-4;
  EXPECT_EQ(message_of([&] { p.validate(); }), "params.b_w must be finite and > 0, got -0.0001");
  p = VehicleParams();
  p.I_zz = NAN;
  EXPECT_EQ(message_of([&] { p.validate(); }), "params.I_zz must be finite and > 0, got nan");
  p = VehicleParams();
  p.g = 0;
  EXPECT_EQ(message_of([&] { p.validate(); }), "params.g must be finite and > 0, got 0");
}

TEST(Validation, RotationSaysHowFarOff) {
  State x;
  x.R(0, 1) = 1e-3;
  const std::string m = message_of([&] { x.validate(); });
  EXPECT_NE(m.find("x.R must be a rotation matrix"), std::string::npos) << m;
  EXPECT_NE(m.find("||R^T R - I||_F = 0.0014142"), std::string::npos) << m;
  State y;
  y.R = -Mat3::Identity();  // orthonormal, det -1
  EXPECT_NE(message_of([&] { y.validate(); }).find("det R = -1"), std::string::npos);
  State z;
  z.omega(2) = INFINITY;
  EXPECT_EQ(message_of([&] { z.validate("x0"); }), "x0.omega must be finite, got [0, 0, inf]");
}

TEST(Validation, FormatDoubleIsShortestRoundTrip) {
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(1e-9), "1e-09");
  EXPECT_EQ(format_double(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(format_double(-INFINITY), "-inf");
  EXPECT_EQ(format_double(100.0), "100");
  EXPECT_EQ(format_double(-0.0001), "-0.0001");
  EXPECT_EQ(format_double(1e20), "1e+20");
}

TEST(Validation, MatrixChecks) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_EQ(message_of([&] { require_shape(m, 6, 6, "Q_c"); }), "Q_c must have shape (6, 6), got (3, 3)");
  m(2, 2) = -2;
  EXPECT_EQ(message_of([&] { require_spd(m, "R_c"); }),
            "R_c must be symmetric positive definite; its smallest eigenvalue is -2");
  EXPECT_NO_THROW(require_spd(Eigen::MatrixXd::Identity(2, 2), "I"));
  EXPECT_EQ(message_of([&] { require_unit_quaternion(Vec4(0, 0, 0, 2), "q0"); }).substr(0, 30),
            "q0 must be a unit quaternion (");
}
