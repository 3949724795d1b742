/// \file
/// Equations of motion B(q) qdd + h(q, qd) + K q + D qd = Q u (eq. 25) over an Arm.
///
/// B is evaluated from the coefficient table of inertia_terms.hpp; h from the Christoffel
/// symbols of that B (eq. 26) written as h = Bdot qd - 1/2 d(qd^T B qd)/dq, term by term, so
/// its cost is linear in the number of coefficients. All functions here are noexcept and
/// allocate nothing for fixed sizes; sizes are asserted (eigen_assert) for dynamic ones.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "flexlink/arm/arm_model.hpp"

namespace flexlink {

namespace detail {

/// cos and sin of Theta_v - Theta_u = theta_{u+1} + ... + theta_v for 1 <= u <= v <= n
/// (indices of the joint frames); the only trigonometry of a call.
template <class ArmT>
struct RelativeAngles {
  typename ArmT::Traits::AngleTable c, s;

  template <class Derived>
  RelativeAngles(const ArmT& arm, const Eigen::MatrixBase<Derived>& q) noexcept {
    const int n = arm.links();
    c.setZero(n + 1, n + 1);
    s.setZero(n + 1, n + 1);
    for (int v = 1; v <= n; ++v) {
      const double cv = std::cos(q(v - 1)), sv = std::sin(q(v - 1));
      c(v, v) = 1.0;
      for (int u = 1; u < v; ++u) {  // e^{i phi_{u,v}} = e^{i phi_{u,v-1}} e^{i theta_v}
        c(u, v) = c(u, v - 1) * cv - s(u, v - 1) * sv;
        s(u, v) = s(u, v - 1) * cv + c(u, v - 1) * sv;
      }
    }
  }
};

}  // namespace detail

/// Inertia matrix B(q) (eqs. 8-11, 32) into `B` (N x N, symmetric, full).
template <class ArmT, class DerivedQ, class DerivedB>
void inertia(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
             Eigen::MatrixBase<DerivedB>& B) noexcept {
  eigen_assert(q.size() == arm.coordinates());
  const detail::RelativeAngles<ArmT> angles(arm, q);
  B.derived().setZero(arm.coordinates(), arm.coordinates());
  for (const InertiaTerm& t : arm.inertiaTerms()) {
    double f = t.cosCoeff * angles.c(t.u, t.v) + t.sinCoeff * angles.s(t.u, t.v);
    if (t.u == 0) f = t.cosCoeff;
    if (t.delta >= 0) f *= q(t.delta);
    B(t.row, t.col) += f;
  }
  for (int col = 0; col < arm.coordinates(); ++col) {
    for (int row = col + 1; row < arm.coordinates(); ++row) B(row, col) = B(col, row);
  }
}

/// Inertia matrix B(q) (eq. 32), returned by value.
template <class ArmT, class DerivedQ>
typename ArmT::Matrix inertia(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  return B;
}

/// Velocity terms of the model from one pass over the coefficient table:
/// `bias` = h(q, qd) (eq. 26), and optionally Bdot(q, qd) and X = d(B qd)/dq at fixed qd.
template <class ArmT, class DerivedQ, class DerivedV>
void velocityTerms(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                   const Eigen::MatrixBase<DerivedV>& qd, typename ArmT::Vector* bias,
                   typename ArmT::Matrix* inertiaRate, typename ArmT::Matrix* momentumJacobian) noexcept {
  using Vector = typename ArmT::Vector;
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  const int N = arm.coordinates();
  const int n = arm.links();
  const detail::RelativeAngles<ArmT> angles(arm, q);
  // Prefix sums of joint rates: d/dt (Theta_v - Theta_u) = S_v - S_u.
  typename ArmT::Traits::ThetaVector rate(n + 1);
  rate(0) = 0.0;
  for (int k = 1; k <= n; ++k) rate(k) = rate(k - 1) + qd(k - 1);
  Vector bdotQd = Vector::Zero(N);   // Bdot qd
  Vector grad = Vector::Zero(N);     // d(qd^T B qd)/dq
  typename ArmT::Traits::ThetaVector thetaGrad = ArmT::Traits::ThetaVector::Zero(n + 1);  // range adds
  if (inertiaRate) inertiaRate->setZero(N, N);
  if (momentumJacobian) momentumJacobian->setZero(N, N);
  for (const InertiaTerm& t : arm.inertiaTerms()) {
    const bool angular = t.u != 0;
    const double c = angular ? angles.c(t.u, t.v) : 1.0;
    const double s = angular ? angles.s(t.u, t.v) : 0.0;
    const double f = angular ? t.cosCoeff * c + t.sinCoeff * s : t.cosCoeff;
    const double df = angular ? t.sinCoeff * c - t.cosCoeff * s : 0.0;  // d f / d phi
    const double g = t.delta >= 0 ? q(t.delta) : 1.0;
    const double gdot = t.delta >= 0 ? qd(t.delta) : 0.0;
    const double phiRate = angular ? rate(t.v) - rate(t.u) : 0.0;
    const double bdot = df * phiRate * g + f * gdot;
    const int a = t.row, b = t.col;
    const double weight = (a == b ? 1.0 : 2.0) * qd(a) * qd(b);
    bdotQd(a) += bdot * qd(b);
    if (a != b) bdotQd(b) += bdot * qd(a);
    if (angular) {  // d/dtheta_k for k = u+1..v (coordinates u..v-1)
      const double value = weight * df * g;
      thetaGrad(t.u) += value;
      thetaGrad(t.v) -= value;
    }
    if (t.delta >= 0) grad(t.delta) += weight * f;
    if (inertiaRate) {
      (*inertiaRate)(a, b) += bdot;
      if (a != b) (*inertiaRate)(b, a) += bdot;
    }
    if (momentumJacobian) {  // X(r, k) = d (B qd)_r / d q_k
      auto add = [&](int r, double qdOther, double derivative, int k) {
        (*momentumJacobian)(r, k) += qdOther * derivative;
      };
      if (angular) {
        for (int k = t.u; k < t.v; ++k) {
          add(a, qd(b), df * g, k);
          if (a != b) add(b, qd(a), df * g, k);
        }
      }
      if (t.delta >= 0) {
        add(a, qd(b), f, t.delta);
        if (a != b) add(b, qd(a), f, t.delta);
      }
    }
  }
  double running = 0.0;
  for (int k = 0; k < n; ++k) {
    running += thetaGrad(k);
    grad(k) += running;
  }
  if (bias) *bias = bdotQd - 0.5 * grad;
}

/// h(q, qd): Coriolis and centrifugal terms by the Christoffel formula (26).
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Vector bias(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                           const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  typename ArmT::Vector h(arm.coordinates());
  velocityTerms(arm, q, qd, &h, nullptr, nullptr);
  return h;
}

/// dB/dt along qd.
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Matrix inertiaRate(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                  const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  typename ArmT::Matrix Bdot(arm.coordinates(), arm.coordinates());
  velocityTerms(arm, q, qd, nullptr, &Bdot, nullptr);
  return Bdot;
}

/// Coriolis matrix of the Christoffel symbols, C_ij = sum_k Gamma_ijk qd_k: C qd = h and
/// Bdot - 2 C is skew-symmetric. Computed as C = (Bdot + X - X^T) / 2 with X = d(B qd)/dq.
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Matrix coriolisMatrix(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                     const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  typename ArmT::Matrix Bdot(arm.coordinates(), arm.coordinates());
  typename ArmT::Matrix X(arm.coordinates(), arm.coordinates());
  velocityTerms(arm, q, qd, nullptr, &Bdot, &X);
  typename ArmT::Matrix C = 0.5 * (Bdot + X - X.transpose());
  return C;
}

/// K q + D qd: the elastic and dissipative generalised forces.
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Vector elasticAndDampingForces(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                              const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  typename ArmT::Vector f = arm.stiffness().cwiseProduct(q) + arm.damping() * qd;
  return f;
}

/// Forward dynamics qdd = B^-1 (Q u - h - K q - D qd) with a Cholesky factorisation of B.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
typename ArmT::Vector forwardDynamics(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                      const Eigen::MatrixBase<DerivedV>& qd,
                                      const Eigen::MatrixBase<DerivedU>& u) noexcept {
  eigen_assert(u.size() == arm.links());
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  typename ArmT::Vector rhs = -bias(arm, q, qd) - elasticAndDampingForces(arm, q, qd);
  rhs.head(arm.links()) += u;
  Eigen::LLT<typename ArmT::Matrix> llt(B);
  llt.solveInPlace(rhs);
  return rhs;
}

/// Inverse dynamics: the generalised forces tau = B qdd + h + K q + D qd (N entries). The arm
/// follows (q, qd, qdd) under joint torques u = tau_{1..n} only if tau_{n+1..N} = 0.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA>
typename ArmT::Vector inverseDynamics(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                      const Eigen::MatrixBase<DerivedV>& qd,
                                      const Eigen::MatrixBase<DerivedA>& qdd) noexcept {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  typename ArmT::Vector tau = B * qdd + bias(arm, q, qd) + elasticAndDampingForces(arm, q, qd);
  return tau;
}

/// Kinetic energy 1/2 qd^T B(q) qd (eq. 8, to first order in the deflections in B).
template <class ArmT, class DerivedQ, class DerivedV>
double kineticEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                     const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  return 0.5 * qd.dot(B * qd);
}

/// Elastic energy 1/2 q^T K q (eq. 13 with eq. 35).
template <class ArmT, class DerivedQ>
double elasticEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  return 0.5 * q.dot(arm.stiffness().cwiseProduct(q));
}

/// Total energy E = 1/2 qd^T B qd + 1/2 q^T K q, conserved by the free undamped model.
template <class ArmT, class DerivedQ, class DerivedV>
double totalEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                   const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  return kineticEnergy(arm, q, qd) + elasticEnergy(arm, q);
}

}  // namespace flexlink
