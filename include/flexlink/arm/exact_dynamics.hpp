/// \file
/// B(q) and h(q, qd) of the geometrically exact model (docs/models.md) by one recursion over the
/// links, the nonlinear model's recursion (nonlinear_dynamics.hpp) with the link integrals of
/// exact_terms.hpp in place of its modal tensors.
///
/// Kinematics: link i's rotation field is alpha_i + psi_i(x), psi_i = phi_i'^T delta_i, with
/// alpha_i = theta_1 + .. + theta_i + sum_{k<i} psi_k(l_k); its points sit at
///   p_i(x) = r_i + e^{i alpha_i} w_i(x),  w_i(x) = integral_0^x e^{i psi_i(s)} ds,
/// r_{i+1} = p_i(l_i): inextensible (|dp/dx| = 1) and unshearable at any deflection, with the
/// bending energy 1/2 integral EI psi'^2 = 1/2 delta^T K delta exactly.
///
/// B = sum over the bodies of J^T M J (a Gram form: positive semidefinite for every q, definite
/// while the Jacobians have full rank); h = sum J^T M a_0 with a_0 the accelerations at qdd = 0,
/// the Christoffel form of this B; a base acceleration added to every a_0 gives the gravity
/// forces (a_base = -g), exact.
#pragma once

#include <Eigen/Core>
#include <complex>

#include "flexlink/arm/exact_terms.hpp"
#include "flexlink/core/planar.hpp"

namespace flexlink {
namespace detail {

template <class ArmT, class Scalar>
struct NonlinearWorkspace;

/// The geometrically exact model's B (through `B`, FullInertia or InertiaTimes) and h + forces
/// of a base acceleration, on the storage of `w` (nonlinearTermsInto's contract).
template <bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class Inertia, class DerivedH>
void exactTermsInto(const ArmT& arm, NonlinearWorkspace<ArmT, typename DerivedQ::Scalar>& w,
                    const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                    std::complex<double> baseAcceleration, Inertia&& B,
                    Eigen::MatrixBase<DerivedH>& h) noexcept {
  using Scalar = typename DerivedQ::Scalar;
  using Complex = Planar<Scalar>;
  using Workspace = NonlinearWorkspace<ArmT, Scalar>;
  using Vector = typename Workspace::Vector;
  const int n = arm.links(), N = arm.coordinates();
  constexpr bool locals = ArmT::Traits::fixedSize;
  typename ArmT::Vector ownA;
  Vector ownAr, ownAi, ownColumn;
  Eigen::Matrix<Scalar, ArmT::Traits::coordinates, 4> ownU, ownV;
  typename Workspace::ExactScratch ownSums;
  auto& a = locals ? ownA : w.a;
  auto& Ar = locals ? ownAr : w.Ar;
  auto& Ai = locals ? ownAi : w.Ai;
  auto& sums = locals ? ownSums : w.exact;
  if constexpr (locals) ownSums.resize(w.exact.Wx.size());
  a.setZero(N);
  Ar.setZero(N);
  Ai.setZero(N);
  if constexpr (WithInertia) B.reset(N);
  if constexpr (WithBias) h.derived().setZero(N);
  // in the frame of link 1, as the nonlinear recursion
  Scalar alpha = -q(0);
  double omega = 0.0;
  const bool base = baseAcceleration != std::complex<double>(0.0, 0.0);
  Complex acceleration = base ? Complex::polar(alpha) * Complex(Scalar(baseAcceleration.real()),
                                                                Scalar(baseAcceleration.imag()))
                              : Complex(Scalar(0.0), Scalar(0.0));
  for (int i = 0; i < n; ++i) {
    const ExactLinkTerms& L = arm.exactTerms(i);
    const LinkParameters& link = arm.link(i);
    const int m = L.modes, o = L.offset;
    a(i) += 1.0;
    alpha += q(i);
    if constexpr (WithBias) omega += qd(i);
    const Complex frame = i == 0 ? Complex(Scalar(1.0), Scalar(0.0)) : Complex::polar(alpha);
    const Complex local = frame.conj() * acceleration;
    const double hubMass = i > 0 ? link.hubMass : 0.0, baseMass = L.density * L.length + hubMass;
    constexpr int Modes = NonlinearScratch<ArmT>::Modes;  // (fixed where every link has it)
    exactLinkSums<WithInertia, WithBias>(L, sums, q.template segment<Modes>(o, m),
                                         qd.template segment<Modes>(o, m), omega, local);
    if constexpr (WithInertia) {
      const Scalar second = sums.second + link.hubInertia;
      const Complex Z = frame * sums.c.turned();
      auto& U = locals ? ownU : w.U;
      auto& V = locals ? ownV : w.V;
      U.col(0) = Ar;
      U.col(1) = Ai;
      U.col(2) = asScalar<Scalar>(a);
      U.col(3) = Z.real() * Ar + Z.imag() * Ai;
      V.col(0) = baseMass * Ar;
      V.col(1) = baseMass * Ai;
      V.col(2) = U.col(3) + second * U.col(2);
      V.col(3) = U.col(2);
      B.addProduct(U, V);
      for (int l = 0; l < m; ++l) {
        const Complex W = frame * Complex(sums.Wx(l), sums.Wy(l));
        Vector& column = locals ? ownColumn : w.column;
        column = W.real() * Ar + W.imag() * Ai + sums.v(l) * U.col(2);
        B.addColumnAndRow(o + l, column);
      }
      // (as a sum expression, as the nonlinear recursion's: InertiaTimes' product of a plain or
      // scaled block of dual numbers with doubles would take Eigen's matrix-vector kernel,
      // which does not mix scalar types)
      using Block = decltype(sums.M.topLeftCorner(m, m));
      B.addBlock(o, m,
                 sums.M.topLeftCorner(m, m) + Eigen::DenseBase<Block>::Constant(m, m, Scalar(0.0)));
    }
    if constexpr (WithBias) {
      const Complex Fb = frame * (sums.F + hubMass * local);
      h.noalias() += Fb.real() * Ar + Fb.imag() * Ai + sums.torque * asScalar<Scalar>(a);
      for (int l = 0; l < m; ++l) h(o + l) += sums.f(l);
      acceleration += frame * ((-omega * omega) * sums.wTip +
                               (2.0 * omega) * sums.wTipRate.turned() + sums.wTipAcceleration);
    }
    // the tip of link i: r_{i+1} = r_i + e^{i alpha_i} w_i(l_i)
    const Complex turn = frame * sums.wTip.turned();
    Ar.noalias() += turn.real() * asScalar<Scalar>(a);
    Ai.noalias() += turn.imag() * asScalar<Scalar>(a);
    for (int j = 0; j < m; ++j) {
      const Complex W = frame * sums.tipDerivative(j);
      Ar(o + j) += W.real();
      Ai(o + j) += W.imag();
      a(o + j) += L.tipSlope(j);
    }
    alpha += mixedDot(L.tipSlope, q.segment(o, m));
    if constexpr (WithBias) omega += L.tipSlope.dot(qd.segment(o, m));
  }
  const Payload& payload = arm.parameters().payload;
  if (payload.mass != 0.0) {
    if constexpr (WithInertia) B.addGram(payload.mass, Ar, Ai);
    if constexpr (WithBias) {
      h.noalias() += payload.mass * (acceleration.real() * Ar + acceleration.imag() * Ai);
    }
  }
  if constexpr (WithInertia) B.addOuter(payload.inertia, asScalar<Scalar>(a));
}

/// First moment integral(p dm) of the geometrically exact arm (links, hubs 2..n, payload), base
/// frame, and the tip w_i(l_i) of every link on the way.
template <class ArmT, class DerivedQ>
std::complex<double> exactFirstMoment(const ArmT& arm,
                                      const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  using Complex = std::complex<double>;
  Complex r(0.0, 0.0), P(0.0, 0.0);
  double alpha = 0.0;
  const Eigen::VectorXd none;
  for (int i = 0; i < arm.links(); ++i) {
    const ExactLinkTerms& L = arm.exactTerms(i);
    typename NonlinearWorkspace<ArmT>::ExactScratch s(L.modes);
    exactLinkSums<false, false>(L, s, q.segment(L.offset, L.modes), none, 0.0, {0.0, 0.0});
    alpha += q(i);
    const Complex frame = std::polar(1.0, alpha);
    if (i > 0) P += arm.link(i).hubMass * r;
    P += L.density * L.length * r + frame * Complex(s.c.x, s.c.y);
    r += frame * Complex(s.wTip.x, s.wTip.y);
    alpha += L.tipSlope.dot(q.segment(L.offset, L.modes));
  }
  P += arm.parameters().payload.mass * r;
  return P;
}

}  // namespace detail
}  // namespace flexlink
