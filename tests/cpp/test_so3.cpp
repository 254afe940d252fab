// Notation section of the paper: hat, vee, exp, log, quaternions; Eq. (7) d_R.
#include <gtest/gtest.h>

#include "test_util.hpp"

using namespace vcpflight;
using namespace vcpflight::testing;

TEST(So3, HatIsTheCrossProductAndVeeInvertsIt) {
  for (int i = 0; i < 100; ++i) {
    const Vec3 w = uniform3(-5, 5), y = uniform3(-5, 5);
    EXPECT_LT(rel_err(hat(w) * y, w.cross(y)), 1e-15);
    EXPECT_LT(rel_err(vee(hat(w)), w), 1e-15);
    EXPECT_LT((hat(w) + hat(w).transpose()).norm(), 1e-15);
  }
}

TEST(So3, ExpIsARotationAndLogInvertsIt) {
  for (int i = 0; i < 200; ++i) {
    // angles from tiny to just below pi
    const Vec3 axis = uniform3(-1, 1).normalized();
    const double angle = i < 20 ? std::pow(10.0, -12 + i * 0.5) : uniform(0.0, M_PI - 1e-9);
    const Mat3 R = exp_so3(angle * axis);
    EXPECT_LT(orthonormality_error(R), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    EXPECT_LT((log_so3(R) - angle * axis).norm(), 1e-12 * std::max(1.0, angle)) << "angle " << angle;
  }
}

TEST(So3, ExpMatchesTheMatrixExponentialSeries) {
  for (int i = 0; i < 20; ++i) {
    const Vec3 phi = uniform3(-2, 2);
    // Taylor series of the matrix exponential, summed to convergence.
    Mat3 term = Mat3::Identity(), sum = Mat3::Identity();
    for (int k = 1; k < 60; ++k) {
      term = term * hat(phi) / k;
      sum += term;
    }
    EXPECT_LT((exp_so3(phi) - sum).norm(), 1e-13);
  }
}

TEST(So3, LogIsAccurateNearAHalfTurn) {
  for (int i = 0; i < 50; ++i) {
    const Vec3 axis = uniform3(-1, 1).normalized();
    const double angle = M_PI - std::pow(10.0, -uniform(3, 12));
    const Vec3 phi = log_so3(exp_so3(angle * axis));
    EXPECT_NEAR(phi.norm(), angle, 1e-9);
    EXPECT_LT((exp_so3(phi) - exp_so3(angle * axis)).norm(), 1e-13);
  }
  // exactly pi: either sign of the axis is a valid logarithm
  const Vec3 phi = log_so3(axis_angle(Vec3::UnitX(), M_PI));
  EXPECT_NEAR(phi.norm(), M_PI, 1e-12);
  EXPECT_NEAR(std::abs(phi.x()), M_PI, 1e-12);
}

TEST(So3, QuaternionRoundTripAndProduct) {
  for (int i = 0; i < 200; ++i) {
    const Mat3 R = random_rotation();
    const Vec4 q = rot_to_quat(R);
    EXPECT_GE(q(0), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((quat_to_rot(q) - R).norm(), 1e-14);
    // quaternion product composes rotations: R(p q) = R(p) R(q)
    const Mat3 S = random_rotation();
    EXPECT_LT((quat_to_rot(quat_multiply(q, rot_to_quat(S))) - R * S).norm(), 1e-14);
  }
  // the quaternion of the axis-angle rotation is (cos(a/2), sin(a/2) n)
  const Vec4 q = rot_to_quat(axis_angle(Vec3(0, 0, 2), 1.0));
  EXPECT_NEAR(q(0), std::cos(0.5), 1e-15);
  EXPECT_NEAR(q(3), std::sin(0.5), 1e-15);
  // a non-unit quaternion is normalised before use
  EXPECT_LT(orthonormality_error(quat_to_rot(3.0 * q)), 1e-15);
}

TEST(So3, QuaternionDerivativeIsEq2) {
  // d/dt R(q(t)) = R hat(omega) when q_dot = q (0, omega) / 2 (Eq. (2) for quaternions)
  for (int i = 0; i < 50; ++i) {
    const Vec4 q = rot_to_quat(random_rotation());
    const Vec3 w = uniform3(-10, 10);
    const Vec4 dq = quat_derivative(q, w);
    const double h = 1e-6;
    const Mat3 Rdot_fd = (quat_to_rot(q + h * dq) - quat_to_rot(q - h * dq)) / (2 * h);
    EXPECT_LT(rel_err(Rdot_fd, quat_to_rot(q) * hat(w)), 1e-8);
    EXPECT_NEAR(q.dot(dq), 0.0, 1e-14);  // preserves the norm
  }
}

TEST(So3, RotationDistanceIsEq7) {
  for (int i = 0; i < 100; ++i) {
    const Mat3 R1 = random_rotation(), R2 = random_rotation();
    const double d = rotation_distance(R1, R2);
    EXPECT_NEAR(d, (Mat3::Identity() - R1.transpose() * R2).norm(), 1e-15);
    EXPECT_NEAR(d, rotation_distance(R2, R1), 1e-14);
    // ||I - R||_F = 2 sqrt(1 - cos theta) for the relative angle theta
    const double theta = log_so3(R1.transpose() * R2).norm();
    EXPECT_NEAR(d, 2.0 * std::sqrt(1.0 - std::cos(theta)), 1e-13);
    // left-invariance: d(Q R1, Q R2) = d(R1, R2)
    const Mat3 Q = random_rotation();
    EXPECT_NEAR(rotation_distance(Q * R1, Q * R2), d, 1e-13);
  }
  EXPECT_EQ(rotation_distance(Mat3::Identity(), Mat3::Identity()), 0.0);
}

TEST(So3, TiltAndProjection) {
  EXPECT_NEAR(tilt_angle(axis_angle(Vec3::UnitX(), M_PI / 4)), M_PI / 4, 1e-15);
  EXPECT_NEAR(tilt_angle(axis_angle(Vec3::UnitY(), M_PI)), M_PI, 1e-15);
  EXPECT_NEAR(tilt_angle(axis_angle(Vec3::UnitZ(), 2.0)), 0.0, 1e-15);
  const Mat3 R = random_rotation();
  const Mat3 noisy = R + 1e-3 * Mat3::Random();
  EXPECT_LT(orthonormality_error(project_to_so3(noisy)), 1e-14);
  EXPECT_LT((project_to_so3(noisy) - R).norm(), 1e-2);
  EXPECT_LT((project_to_so3(R) - R).norm(), 1e-14);
}

TEST(So3, AxisAngleRejectsAZeroAxis) {
  EXPECT_THROW(axis_angle(Vec3::Zero(), 1.0), InvalidArgument);
  EXPECT_THROW(axis_angle(Vec3(NAN, 0, 0), 1.0), InvalidArgument);
  EXPECT_THROW(quat_to_rot_checked(Vec4(2, 0, 0, 0)), InvalidArgument);
  EXPECT_NO_THROW(quat_to_rot_checked(Vec4(1, 0, 0, 0)));
}
