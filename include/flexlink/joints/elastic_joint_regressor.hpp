/// \file
/// The equations of an ElasticJointArm (elastic_joint_derivatives.hpp) are linear in the link
/// model's parameters (regressor.hpp, first-order model) and in each joint's
///   J_m,i, k_i, d_i, viscous_i, coulomb_i
/// (the gear ratios r_i and the Coulomb smoothing rates are known constants):
///   F(x, x', x'') = Y(x, x', x'') pi,   pi = (pi_links, J_m,1, k_1, d_1, viscous_1, coulomb_1,
///   ...)
/// with the columns of joint i
///   J_m,i:     links a_i (a_i^T q'' + c theta_m,i''), motor i c a_i^T q'' + theta_m,i''
///   k_i, d_i:  link row theta_i -s, motor i s / r_i, with s = theta_m,i / r_i - theta_i (or its
///              rate)
///   viscous_i, coulomb_i: motor i theta_m,i', tanh(theta_m,i' / smoothing_i).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "flexlink/arm/regressor.hpp"
#include "flexlink/joints/elastic_joint_arm.hpp"

namespace flexlink {

/// Which parameter of joint `RegressorParameter::row` a Kind::Joint entry is (its `basis`).
enum JointParameter { MotorInertia, JointStiffness, JointDamping, MotorViscous, MotorCoulomb };
constexpr int kJointParameters = 5;

/// The link model's layout, then the five parameters of each joint; setup path.
template <class LinkArm>
std::vector<RegressorParameter> regressorLayout(const ElasticJointArm<LinkArm>& arm) {
  std::vector<RegressorParameter> layout = regressorLayout(arm.linkArm());
  static const char* const names[kJointParameters] = {"J_m", "k", "d", "friction viscous",
                                                      "friction coulomb"};
  for (int i = 0; i < arm.links(); ++i) {
    for (int w = 0; w < kJointParameters; ++w) {
      RegressorParameter p;
      p.kind = RegressorParameter::Kind::Joint;
      p.row = i;
      p.basis = w;
      p.description = std::string(names[w]) + " of joint " + std::to_string(i + 1);
      layout.push_back(p);
    }
  }
  return layout;
}

/// pi of the arm, in the order of regressorLayout.
template <class LinkArm>
Eigen::VectorXd regressorParameters(const ElasticJointArm<LinkArm>& arm) {
  const Eigen::VectorXd links = regressorParameters(arm.linkArm());
  const int n = arm.links();
  Eigen::VectorXd pi(links.size() + kJointParameters * n);
  pi.head(links.size()) = links;
  for (int i = 0; i < n; ++i) {
    auto joint = pi.segment(links.size() + kJointParameters * i, kJointParameters);
    joint << arm.motorInertia()(i), arm.jointStiffness()(i), arm.jointDamping()(i),
        arm.frictionViscous()(i), arm.frictionCoulomb()(i);
  }
  return pi;
}

/// Y(x, x', x'') into `Y` ((N + n) x regressorLayout(arm).size(), sized by the caller; the
/// link model's columns are the first Y.cols() - 5 n).
template <class LinkArm, class DerivedX, class DerivedV, class DerivedA, class DerivedY>
void regressor(const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<DerivedX>& x,
               const Eigen::MatrixBase<DerivedV>& xd, const Eigen::MatrixBase<DerivedA>& xdd,
               Eigen::MatrixBase<DerivedY>& Y) noexcept(LinkArm::Traits::fixedSize) {
  const int n = arm.links(), N = arm.linkCoordinates();
  const Eigen::Index linkColumns = Y.cols() - kJointParameters * n;
  eigen_assert(Y.rows() == N + n && linkColumns >= 0);
  Y.setZero();
  auto links = Y.topLeftCorner(N, linkColumns);
  regressor(arm.linkArm(), x.head(N), xd.head(N), xdd.head(N), links);
  const double c = arm.couplingFactor();
  for (int i = 0; i < n; ++i) {
    const Eigen::Index col = linkColumns + kJointParameters * i;
    const double r = arm.gearRatio()(i), w = xd(N + i);
    const double carried = arm.carrier().row(i).dot(xdd.head(N));
    Y.col(col + MotorInertia).head(N) =
        arm.carrier().row(i).transpose() * (carried + c * xdd(N + i));
    Y(N + i, col + MotorInertia) = c * carried + xdd(N + i);
    const double twist = x(N + i) / r - x(i), slip = w / r - xd(i);
    Y(i, col + JointStiffness) = -twist;
    Y(N + i, col + JointStiffness) = twist / r;
    Y(i, col + JointDamping) = -slip;
    Y(N + i, col + JointDamping) = slip / r;
    Y(N + i, col + MotorViscous) = w;
    Y(N + i, col + MotorCoulomb) = std::tanh(w / arm.frictionSmoothing()(i));
  }
}

}  // namespace flexlink
