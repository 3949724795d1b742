/// \file
/// The paper's explicit model of a two-link arm with two modes per link (Sec. VI, eqs.
/// 32-35 and the Appendix), written coefficient by coefficient so it can be read next to the
/// paper. Misreadings and printing errors are corrected as listed in docs/errata.md
/// (b_111, b_221, b_342, h_107, h_117, h_118, h_412, h_413). It is an independent
/// check of the general template and a baseline for the benchmarks.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/core/cholesky.hpp"

namespace flexlink {

/// Explicit two-link, two-mode model; q = (theta1, theta2, delta11, delta12, delta21, delta22).
class TwoLinkExplicitModel {
 public:
  using Vector = Eigen::Matrix<double, 6, 1>;
  using Matrix = Eigen::Matrix<double, 6, 6>;

  /// Takes the mode data (phi_e, phi'_e, v, w, omega) from `arm`, which must use the paper's
  /// boundary conditions ((MD)_1 = 0, eq. 28 and 29).
  template <int... Modes>
  explicit TwoLinkExplicitModel(const Arm<2, Modes...>& arm) {
    static_assert(ArmTraits<2, Modes...>::coordinates == 6, "two links, two modes each");
    if (arm.hasGravity()) {
      throw InvalidParameter(
          "gravity: the paper's explicit model is for the horizontal plane; got (" +
          detail::formatValue(arm.gravity().real()) + ", " +
          detail::formatValue(arm.gravity().imag()) + ") m/s^2");
    }
    const LinkParameters& L1 = arm.link(0);
    const LinkParameters& L2 = arm.link(1);
    const Payload& P = arm.parameters().payload;
    const auto& s1 = arm.modeSet(0);
    const auto& s2 = arm.modeSet(1);
    const double l1 = L1.length, l2 = L2.length, m1 = L1.mass(), m2 = L2.mass();
    const double d2 = 0.5 * l2, Jo1 = m1 * l1 * l1 / 3.0, Jo2 = m2 * l2 * l2 / 3.0;
    const double Jh1 = L1.hubInertia, Jh2 = L2.hubInertia, mh2 = L2.hubMass;
    const double mp = P.mass, Jp = P.inertia;
    const double p11 = s1.tipValue()(0), p12 = s1.tipValue()(1);
    const double dp11 = s1.tipSlope()(0), dp12 = s1.tipSlope()(1);
    const double p21 = s2.tipValue()(0), p22 = s2.tipValue()(1);
    const double dp21 = s2.tipSlope()(0), dp22 = s2.tipSlope()(1);
    const double w11 = s1.w()(0), w12 = s1.w()(1);
    const double v21 = s2.v()(0), v22 = s2.v()(1), w21 = s2.w()(0), w22 = s2.w()(1);
    const double md = m2 * d2 + mp * l2;  // m2 d2 + mp l2
    const double JL1 = Jh2 + Jo2 + Jp + mp * l2 * l2;
    const double ML1 = mh2 + m2 + mp;
    const double e21 = v21 + mp * p21, e22 = v22 + mp * p22;  // t21, t22
    const double cross = p11 * dp12 - p12 * dp11;
    // Appendix, coefficients of B (eq. 32).
    b111 = Jh1 + Jo1 + Jh2 + Jo2 + (m2 + mh2 + mp) * l1 * l1 + Jp + mp * l2 * l2;
    b112 = 2 * md * l1;
    b113 = 2 * md;
    b114 = -2 * l1;
    b121 = Jh2 + Jo2 + Jp + mp * l2 * l2;
    b122 = md * l1;
    b123 = md;
    b124 = -l1;
    b131 = w11 + JL1 * dp11 + ML1 * l1 * p11;
    b132 = md * (p11 + l1 * dp11);
    b133 = -(p11 + l1 * dp11);
    b134 = -md * cross;
    b141 = w12 + JL1 * dp12 + ML1 * l1 * p12;
    b142 = md * (p12 + l1 * dp12);
    b143 = -(p12 + l1 * dp12);
    b144 = md * cross;
    b151 = w21 + Jp * dp21 + mp * l2 * p21;
    b152 = e21 * l1;
    b153 = e21;
    b161 = w22 + Jp * dp22 + mp * l2 * p22;
    b162 = e22 * l1;
    b163 = e22;
    b221 = Jh2 + Jo2 + Jp + mp * l2 * l2;
    b231 = JL1 * dp11;
    b232 = md * p11;
    b233 = -p11;
    b234 = -md * p11;
    b241 = JL1 * dp12;
    b242 = md * p12;
    b243 = -p12;
    b244 = -md * p12;
    b251 = w21 + Jp * dp21 + mp * l2 * p21;
    b261 = w22 + Jp * dp22 + mp * l2 * p22;
    b331 = m1;
    b332 = 2 * md * p11 * dp11;
    b333 = -2 * p11 * dp11;
    b341 = 0;
    b342 = md * (p11 * dp12 + p12 * dp11);
    b343 = -(p11 * dp12 + p12 * dp11);
    b351 = b251 * dp11;
    b352 = e21 * p11;
    b353 = -e21 * p11;
    b361 = b261 * dp11;
    b362 = e22 * p11;
    b363 = -e22 * p11;
    b441 = m1;
    b442 = 2 * md * p12 * dp12;
    b443 = -2 * p12 * dp12;
    b451 = b251 * dp12;
    b452 = e21 * p12;
    b453 = -e21 * p12;
    b461 = b261 * dp12;
    b462 = e22 * p12;
    b463 = -e22 * p12;
    b551 = m2;
    b561 = 0;
    b661 = m2;
    t11 = p11 - l1 * dp11;
    t12 = p12 - l1 * dp12;
    t21 = e21;
    t22 = e22;
    t31 = dp11;
    t32 = dp12;
    // Appendix, coefficients of h (eq. 34).
    h101 = -2 * md * l1;
    h102 = 2 * md * (p11 - l1 * dp11);
    h103 = 2 * md * (p12 - l1 * dp12);
    h104 = -2 * e21 * l1;
    h105 = -2 * e22 * l1;
    h106 = -md * l1;
    h107 = -2 * md * l1 * dp11;  // erratum: factor 2
    h108 = -2 * md * l1 * dp12;
    h109 = -2 * e21 * l1;
    h110 = -2 * e22 * l1;
    h111 = -2 * e21 * l1 * dp11;
    h112 = -2 * e22 * l1 * dp11;
    h113 = -2 * e21 * l1 * dp12;
    h114 = -2 * e22 * l1 * dp12;
    h115 = 2 * md;
    h116 = md;
    h117 = e21;
    h118 = e22;  // erratum: sign
    h119 = -2 * l1;
    h120 = -l1;
    h121 = -(p11 + l1 * dp11);
    h122 = -(p12 + l1 * dp12);
    h123 = -md * cross;
    h124 = md * cross;
    h201 = md * l1;
    h202 = 2 * md * p11;
    h203 = 2 * md * p12;
    h204 = -md;
    h205 = -e21;
    h206 = -e22;
    h207 = l1;
    h208 = p11 + l1 * dp11;
    h209 = p12 + l1 * dp12;
    h210 = md * cross;
    h211 = -md * cross;
    h212 = p11 * dp11;
    h213 = p11 * dp12 + p12 * dp11;
    h214 = e21 * p11;
    h215 = e22 * p11;
    h216 = p12 * dp12;
    h217 = e21 * p12;
    h218 = e22 * p12;
    h301 = -md * (p11 - l1 * dp11);
    h302 = -2 * md * p11;
    h303 = -2 * md * cross;
    h304 = -2 * e21 * p11;
    h305 = -2 * e22 * p11;
    h306 = -md * p11;
    h307 = -2 * md * p11 * dp11;
    h308 = -2 * md * p11 * dp12;
    h309 = -2 * e21 * p11;
    h310 = -2 * e22 * p11;
    h311 = -2 * e21 * p11 * dp11;
    h312 = -2 * e22 * p11 * dp11;
    h313 = -2 * e21 * p11 * dp12;
    h314 = -2 * e22 * p11 * dp12;
    h315 = -(p11 + l1 * dp11);
    h316 = -p11;
    h317 = -2 * p11 * dp11;
    h318 = -(p11 * dp12 + p12 * dp11);
    h319 = -md * p11;
    h320 = -e21 * p11;
    h321 = -e22 * p11;
    h322 = -md * cross;
    h401 = -md * (p12 - l1 * dp12);
    h402 = -2 * md * p12;
    h403 = 2 * md * cross;
    h404 = -2 * e21 * p12;
    h405 = -2 * e22 * p12;
    h406 = -md * p12;
    h407 = -2 * md * p12 * dp11;
    h408 = -2 * md * p12 * dp12;
    h409 = -2 * e21 * p12;
    h410 = -2 * e22 * p12;
    h411 = -2 * e21 * p12 * dp11;
    h412 = -2 * e22 * p12 * dp11;  // erratum: phi'11e
    h413 = -2 * e21 * p12 * dp12;  // erratum: phi'12e
    h414 = -2 * e22 * p12 * dp12;
    h415 = -(p12 + l1 * dp12);
    h416 = -p12;
    h417 = -(p11 * dp12 + p12 * dp11);
    h418 = -2 * p12 * dp12;
    h419 = -md * p12;
    h420 = -e21 * p12;
    h421 = -e22 * p12;
    h422 = md * cross;
    h501 = e21 * l1;
    h502 = 2 * e21 * p11;
    h503 = 2 * e21 * p12;
    h504 = e21;
    h505 = -e21 * p11;
    h506 = -e21 * p12;
    h601 = e22 * l1;
    h602 = 2 * e22 * p11;
    h603 = 2 * e22 * p12;
    h604 = e22;
    h605 = -e22 * p11;
    h606 = -e22 * p12;
    stiffness_ = arm.stiffness();
    damping_ = arm.damping();
  }

  /// B(q), eq. (32).
  template <class Derived>
  Matrix inertia(const Eigen::MatrixBase<Derived>& q) const noexcept {
    const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
    const double d11 = q(2), d12 = q(3), d21 = q(4), d22 = q(5);
    const double t1 = t11 * d11 + t12 * d12, t2 = t21 * d21 + t22 * d22, t3 = t31 * d11 + t32 * d12;
    Matrix B;
    B(0, 0) = b111 + b112 * c2 + (b113 * t1 + b114 * t2) * s2;
    B(0, 1) = b121 + b122 * c2 + (b123 * t1 + b124 * t2) * s2;
    B(0, 2) = b131 + b132 * c2 + (b133 * t2 + b134 * d12) * s2;
    B(0, 3) = b141 + b142 * c2 + (b143 * t2 + b144 * d11) * s2;
    B(0, 4) = b151 + b152 * c2 + b153 * t1 * s2;
    B(0, 5) = b161 + b162 * c2 + b163 * t1 * s2;
    B(1, 1) = b221;
    B(1, 2) = b231 + b232 * c2 + (b233 * t2 + b234 * t3) * s2;
    B(1, 3) = b241 + b242 * c2 + (b243 * t2 + b244 * t3) * s2;
    B(1, 4) = b251;
    B(1, 5) = b261;
    B(2, 2) = b331 + b332 * c2 + b333 * t2 * s2;
    B(2, 3) = b341 + b342 * c2 + b343 * t2 * s2;
    B(2, 4) = b351 + b352 * c2 + b353 * t3 * s2;
    B(2, 5) = b361 + b362 * c2 + b363 * t3 * s2;
    B(3, 3) = b441 + b442 * c2 + b443 * t2 * s2;
    B(3, 4) = b451 + b452 * c2 + b453 * t3 * s2;
    B(3, 5) = b461 + b462 * c2 + b463 * t3 * s2;
    B(4, 4) = b551;
    B(4, 5) = b561;
    B(5, 5) = b661;
    for (int c = 0; c < 6; ++c) {
      for (int r = c + 1; r < 6; ++r) B(r, c) = B(c, r);
    }
    return B;
  }

  /// h(q, qd), eq. (34).
  template <class DerivedQ, class DerivedV>
  Vector bias(const Eigen::MatrixBase<DerivedQ>& q,
              const Eigen::MatrixBase<DerivedV>& qd) const noexcept {
    const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
    const double d11 = q(2), d12 = q(3), d21 = q(4), d22 = q(5);
    const double t1 = t11 * d11 + t12 * d12, t2 = t21 * d21 + t22 * d22, t3 = t31 * d11 + t32 * d12;
    const double th1 = qd(0), th2 = qd(1), e11 = qd(2), e12 = qd(3), e21 = qd(4), e22 = qd(5);
    Vector h;
    h(0) = ((h101 * th2 + h102 * e11 + h103 * e12 + h104 * e21 + h105 * e22) * th1 +
            (h106 * th2 + h107 * e11 + h108 * e12 + h109 * e21 + h110 * e22) * th2 +
            (h111 * e21 + h112 * e22) * e11 + (h113 * e21 + h114 * e22) * e12) *
               s2 +
           ((h115 * th1 + h116 * th2 + h117 * e21 + h118 * e22) * t1 +
            (h119 * th1 + h120 * th2 + h121 * e11 + h122 * e12) * t2 + h123 * d12 * e11 +
            h124 * d11 * e12) *
               th2 * c2;
    h(1) = (h201 * th1 + h202 * e11 + h203 * e12) * th1 * s2 +
           (((h204 * th1 + h205 * e21 + h206 * e22) * t1 +
             (h207 * th1 + h208 * e11 + h209 * e12) * t2 + h210 * d12 * e11 + h211 * d11 * e12) *
                th1 +
            ((h212 * e11 + h213 * e12) * t2 + (h214 * e21 + h215 * e22) * t3) * e11 +
            (h216 * e12 * t2 + (h217 * e21 + h218 * e22) * t3) * e12) *
               c2;
    h(2) = ((h301 * th1 + h302 * th2 + h303 * e12 + h304 * e21 + h305 * e22) * th1 +
            (h306 * th2 + h307 * e11 + h308 * e12 + h309 * e21 + h310 * e22) * th2 +
            (h311 * e21 + h312 * e22) * e11 + (h313 * e21 + h314 * e22) * e12) *
               s2 +
           ((h315 * th1 + h316 * th2 + h317 * e11 + h318 * e12) * t2 +
            (h319 * th2 + h320 * e21 + h321 * e22) * t3 + h322 * d12 * th1) *
               th2 * c2;
    h(3) = ((h401 * th1 + h402 * th2 + h403 * e11 + h404 * e21 + h405 * e22) * th1 +
            (h406 * th2 + h407 * e11 + h408 * e12 + h409 * e21 + h410 * e22) * th2 +
            (h411 * e21 + h412 * e22) * e11 + (h413 * e21 + h414 * e22) * e12) *
               s2 +
           ((h415 * th1 + h416 * th2 + h417 * e11 + h418 * e12) * t2 +
            (h419 * th2 + h420 * e21 + h421 * e22) * t3 + h422 * d11 * th1) *
               th2 * c2;
    h(4) = (h501 * th1 + h502 * e11 + h503 * e12) * th1 * s2 +
           (h504 * t1 * th1 + (h505 * e11 + h506 * e12) * t3) * th2 * c2;
    h(5) = (h601 * th1 + h602 * e11 + h603 * e12) * th1 * s2 +
           (h604 * t1 * th1 + (h605 * e11 + h606 * e12) * t3) * th2 * c2;
    return h;
  }

  /// qdd = B^-1 (Q u - h - K q - D qd).
  template <class DerivedQ, class DerivedV, class DerivedU>
  Vector forwardDynamics(const Eigen::MatrixBase<DerivedQ>& q,
                         const Eigen::MatrixBase<DerivedV>& qd,
                         const Eigen::MatrixBase<DerivedU>& u) const noexcept {
    Vector rhs = -bias(q, qd) - stiffness_.cwiseProduct(q) - damping_ * qd;
    rhs.head<2>() += u;
    Matrix B = inertia(q);
    choleskySolveInPlace(B, rhs);  // L D L^T of all of B (the template eliminates link 2 first)
    return rhs;
  }

 private:
  double b111, b112, b113, b114, b121, b122, b123, b124, b131, b132, b133, b134, b141, b142, b143,
      b144, b151, b152, b153, b161, b162, b163, b221, b231, b232, b233, b234, b241, b242, b243,
      b244, b251, b261, b331, b332, b333, b341, b342, b343, b351, b352, b353, b361, b362, b363,
      b441, b442, b443, b451, b452, b453, b461, b462, b463, b551, b561, b661;
  double t11, t12, t21, t22, t31, t32;
  double h101, h102, h103, h104, h105, h106, h107, h108, h109, h110, h111, h112, h113, h114, h115,
      h116, h117, h118, h119, h120, h121, h122, h123, h124;
  double h201, h202, h203, h204, h205, h206, h207, h208, h209, h210, h211, h212, h213, h214, h215,
      h216, h217, h218;
  double h301, h302, h303, h304, h305, h306, h307, h308, h309, h310, h311, h312, h313, h314, h315,
      h316, h317, h318, h319, h320, h321, h322;
  double h401, h402, h403, h404, h405, h406, h407, h408, h409, h410, h411, h412, h413, h414, h415,
      h416, h417, h418, h419, h420, h421, h422;
  double h501, h502, h503, h504, h505, h506, h601, h602, h603, h604, h605, h606;
  Vector stiffness_;
  Matrix damping_;
};

}  // namespace flexlink
