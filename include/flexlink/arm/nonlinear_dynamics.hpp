/// \file
/// B(q) and h(q, qd) of the nonlinear model (docs/models.md) by one recursion over the links.
///
/// Kinematics: link i's frame turns by alpha_i = theta_1 + .. + theta_i + sum_{k<i} y_k'(l_k)
/// (the exact end rotation), and its point at abscissa x sits at
///   p_i(x) = r_i + e^{i alpha_i} w_i(x),  w_i(x) = x + u_i(x) + i y_i(x),
/// with the axial foreshortening u_i(x) = -1/2 delta_i^T G_i(x) delta_i of the inextensible link
/// (nonlinear_terms.hpp); r_{i+1} = p_i(l_i). Planar vectors are complex numbers.
///
/// B = sum over the bodies of J^T M J (links by their modal tensors, hubs, payload): symmetric
/// positive semidefinite for every q by construction, definite whenever the Jacobians have full
/// rank. h = sum over the bodies of J^T M a_0, a_0 the acceleration of the body at qdd = 0, which
/// equals the Christoffel form (eq. 26) of this B. A base acceleration a_base added to every
/// a_0 gives the generalised gravity forces for a_base = -g. The angular velocities are linear in
/// qd with constant coefficients (d alpha_i/dq does not depend on q), so the hubs and the payload
/// rotate without a bias term.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <complex>
#include <type_traits>
#include <utility>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/exact_terms.hpp"
#include "flexlink/core/planar.hpp"

namespace flexlink {
namespace detail {

/// Per-call scratch of the recursion, sized by the arm type (no allocation for fixed sizes).
template <class ArmT>
struct NonlinearScratch {
  using Traits = typename ArmT::Traits;
  // (at least 2: GCC 12 warns about packet loads from 1-element buffers in loops that never run)
  static constexpr int Capacity =
      Traits::coordinates == Eigen::Dynamic ? Eigen::Dynamic : std::max(Traits::coordinates, 2);
  /// The mode count of every link if the type fixes one (> 0) for all (loops over it unroll).
  static constexpr int uniformModes() {
    if (Traits::links == Eigen::Dynamic) return Eigen::Dynamic;
    const int m = Traits::modesOf(0);
    for (int i = 1; i < Traits::links; ++i) {
      if (Traits::modesOf(i) != m) return Eigen::Dynamic;
    }
    return m;
  }
  static constexpr int Modes = uniformModes() == 0 ? Eigen::Dynamic : uniformModes();
  template <class S>
  using Local = std::conditional_t<Modes != Eigen::Dynamic, Eigen::Matrix<S, Modes, 1>,
                                   Eigen::Matrix<S, Eigen::Dynamic, 1, 0, Capacity, 1>>;
  template <class S>
  using LocalMatrix =
      std::conditional_t<Modes != Eigen::Dynamic, Eigen::Matrix<S, Modes, Modes>,
                         Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, Capacity, Capacity>>;
};

/// The recursion's working storage, sized once for an arm (ArmData holds one for a nonlinear or
/// geometrically exact arm): per-link vectors and matrices for the largest mode count, used
/// through views of the link's size, so that a call allocates nothing, also for run-time sizes.
template <class ArmT, class Scalar = double>
struct NonlinearWorkspace {
  using Types = NonlinearScratch<ArmT>;
  static constexpr int NC = ArmT::Traits::coordinates;
  using Vector = Eigen::Matrix<Scalar, NC, 1>;
  /// the geometrically exact model's link integrals (exact_terms.hpp)
  using ExactScratch = ExactLinkScratch<Scalar, Types::Modes, Types::Capacity>;
  ExactScratch exact;
  typename Types::template Local<Scalar> d, Gd, GxD, MphiD, tipGd, Ydd, Pd, Rdd, RTdd;
  typename Types::template Local<double> dd, GdRate;
  typename Types::template LocalMatrix<Scalar> P, R, Y;
  typename ArmT::Vector a;            ///< d alpha / dq (constant coefficients)
  Vector Ar, Ai, column;              ///< d r_i / dq, real and imaginary parts; a column of B
  Eigen::Matrix<Scalar, NC, 4> U, V;  ///< B's rank-4 update of a link

  explicit NonlinearWorkspace(const ArmT& arm)
      : a(arm.coordinates()),
        Ar(arm.coordinates()),
        Ai(arm.coordinates()),
        column(arm.coordinates()),
        U(arm.coordinates(), 4),
        V(arm.coordinates(), 4) {
    int m = 0;
    for (int i = 0; i < arm.links(); ++i) m = std::max(m, arm.modes(i));
    if constexpr (Types::Modes != Eigen::Dynamic) m = Types::Modes;
    for (auto* x : {&d, &Gd, &GxD, &MphiD, &tipGd, &Ydd, &Pd, &Rdd, &RTdd}) x->resize(m);
    for (auto* x : {&dd, &GdRate}) x->resize(m);
    for (auto* x : {&P, &R, &Y}) x->resize(m, m);
    exact.resize(m);
  }
};

/// y = A x for the small per-link matrices (m <= 20), as plain loops: Eigen's dynamic-size
/// matrix-vector product dispatches to a general kernel whose call costs more than the work.
template <class A, class X, class Y>
EIGEN_ALWAYS_INLINE void smallProduct(const A& a, const X& x, Y& y, int size) noexcept {
  constexpr int M = Y::SizeAtCompileTime;
  const int m = M != Eigen::Dynamic ? M : size;
  y.resize(m);
  for (int i = 0; i < m; ++i) {
    typename Y::Scalar sum(0.0);
    for (int j = 0; j < m; ++j) sum += a(i, j) * x(j);
    y(i) = sum;
  }
}
/// y = A^T x, likewise.
template <class A, class X, class Y>
EIGEN_ALWAYS_INLINE void smallTransposedProduct(const A& a, const X& x, Y& y, int size) noexcept {
  constexpr int M = Y::SizeAtCompileTime;
  const int m = M != Eigen::Dynamic ? M : size;
  y.resize(m);
  for (int j = 0; j < m; ++j) {
    typename Y::Scalar sum(0.0);
    for (int i = 0; i < m; ++i) sum += a(i, j) * x(i);
    y(j) = sum;
  }
}
/// x . y for vectors whose scalars may differ (double and a differentiation scalar).
template <class X, class Y>
EIGEN_ALWAYS_INLINE auto mixedDot(const X& x, const Y& y) noexcept {
  using SX = typename X::Scalar;
  using SY = typename Y::Scalar;
  if constexpr (std::is_same_v<SX, SY>) {
    return x.dot(y);
  } else {
    using R = std::conditional_t<std::is_same_v<SX, double>, SY, SX>;
    R sum(0.0);
    for (Eigen::Index i = 0; i < x.size(); ++i) sum += x(i) * y(i);
    return sum;
  }
}
/// A constant (double) vector or matrix in the recursion's scalar type (a no-op for double).
template <class S, class Derived>
EIGEN_ALWAYS_INLINE decltype(auto) asScalar(const Eigen::MatrixBase<Derived>& x) noexcept {
  return x.template cast<S>();
}

/// Where the recursion puts B: the matrix itself (FullInertia) or only its product B x with a
/// given x (InertiaTimes: what inverse dynamics needs, N times less work for the rank-4 terms).
template <class DerivedB>
struct FullInertia {
  Eigen::MatrixBase<DerivedB>& B;
  void reset(int N) { B.derived().setZero(N, N); }
  // (run-time sizes: coefficient-based products, which allocate no temporaries)
  static constexpr bool fixed = DerivedB::SizeAtCompileTime != Eigen::Dynamic;
  template <class U, class V>
  void addProduct(const U& u, const V& v) {  // B += U V^T
    if constexpr (fixed) {
      B.noalias() += u * v.transpose();
    } else {
      B.noalias() += u.lazyProduct(v.transpose());
    }
  }
  template <class V>
  void addGram(double mass, const V& u, const V& v) {  // B += mass (u u^T + v v^T)
    if constexpr (fixed) {
      B.noalias() += mass * (u * u.transpose() + v * v.transpose());
    } else {
      for (Eigen::Index c = 0; c < B.cols(); ++c) {
        const auto uc = mass * u(c), vc = mass * v(c);
        B.col(c) += uc * u + vc * v;
      }
    }
  }
  template <class V>
  void addOuter(double mass, const V& u) {  // B += mass u u^T
    if constexpr (fixed) {
      B.noalias() += mass * u * u.transpose();
    } else {
      for (Eigen::Index c = 0; c < B.cols(); ++c) B.col(c) += (mass * u(c)) * u;
    }
  }
  template <class C>
  void addColumnAndRow(int k, const C& column) {  // B.col(k) += c, B.row(k) += c^T
    B.col(k) += column;
    B.row(k) += column.transpose();
  }
  template <class M>
  void addBlock(int o, int m, const M& block) {
    B.block(o, o, m, m) += block;
  }
};
template <class DerivedY, class DerivedX>
struct InertiaTimes {
  Eigen::MatrixBase<DerivedY>& y;  // B x
  const Eigen::MatrixBase<DerivedX>& x;
  void reset(int N) { y.derived().setZero(N); }
  template <class U, class V>
  void addProduct(const U& u, const V& v) {
    y.noalias() += u * (v.transpose() * x);
  }
  template <class V>
  void addGram(double mass, const V& u, const V& v) {
    y.noalias() += (mass * mixedDot(u, x)) * u + (mass * mixedDot(v, x)) * v;
  }
  template <class V>
  void addOuter(double mass, const V& u) {
    y.noalias() += (mass * mixedDot(u, x)) * u;
  }
  template <class C>
  void addColumnAndRow(int k, const C& column) {
    y.noalias() += x(k) * column;
    y(k) += mixedDot(column, x);
  }
  template <class M>
  void addBlock(int o, int m, const M& block) {
    y.segment(o, m).noalias() += block * x.segment(o, m);
  }
};

template <bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class Inertia, class DerivedH>
void exactTermsInto(const ArmT& arm, NonlinearWorkspace<ArmT, typename DerivedQ::Scalar>& w,
                    const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                    std::complex<double> baseAcceleration, Inertia&& B,
                    Eigen::MatrixBase<DerivedH>& h) noexcept;

/// Evaluates B (if `B`) and h + generalised forces of a base acceleration (if `h`), for the
/// nonlinear model (the geometrically exact model: exact_dynamics.hpp), in the storage of `w`
/// (allocates nothing). qd is read only when h is requested. The scalar type of q, B and h is
/// double, or a forward-mode differentiation scalar (derivatives.hpp: d tau / d q); qd stays
/// double.
template <bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class Inertia, class DerivedH>
void nonlinearTermsInto(const ArmT& arm, NonlinearWorkspace<ArmT, typename DerivedQ::Scalar>& w,
                        const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                        std::complex<double> baseAcceleration, Inertia&& B,
                        Eigen::MatrixBase<DerivedH>& h) noexcept {
  if (arm.isGeometricallyExact()) {
    exactTermsInto<WithInertia, WithBias>(arm, w, q, qd, baseAcceleration, std::forward<Inertia>(B),
                                          h);
    return;
  }
  using Scalar = typename DerivedQ::Scalar;
  using Complex = Planar<Scalar>;
  using Vector = typename NonlinearWorkspace<ArmT, Scalar>::Vector;
  const int n = arm.links(), N = arm.coordinates();
  // Fixed sizes work in locals (measured: 25% faster than in the workspace, which the compiler
  // cannot keep apart from B and h), run-time sizes in the workspace (no allocation); the
  // unused locals are empty.
  constexpr bool locals = ArmT::Traits::fixedSize;
  typename ArmT::Vector ownA;
  Vector ownAr, ownAi, ownColumn;
  Eigen::Matrix<Scalar, ArmT::Traits::coordinates, 4> ownU, ownV;
  using Types = NonlinearScratch<ArmT>;
  typename Types::template Local<Scalar> ownD, ownGd, ownGxD, ownMphiD, ownTipGd, ownYdd, ownPd,
      ownRdd, ownRTdd;
  typename Types::template Local<double> ownDd, ownGdRate;
  typename Types::template LocalMatrix<Scalar> ownP, ownR, ownY;
  // d alpha / dq (constant coefficients), and d r_i / dq as real and imaginary parts
  auto& a = locals ? ownA : w.a;
  auto& Ar = locals ? ownAr : w.Ar;
  auto& Ai = locals ? ownAi : w.Ai;
  a.setZero();
  Ar.setZero();
  Ai.setZero();
  if constexpr (WithInertia) B.reset(N);
  if constexpr (WithBias) h.derived().setZero(N);
  // Everything is expressed in the frame of link 1 (B and h do not depend on where the whole arm
  // points; only the base acceleration does): one sine and cosine per link after the first.
  Scalar alpha = -q(0);
  double omega = 0.0;
  const bool base = baseAcceleration != std::complex<double>(0.0, 0.0);
  Complex acceleration =  // a_0 of r_i, in link 1's frame
      base ? Complex::polar(alpha) *
                 Complex(Scalar(baseAcceleration.real()), Scalar(baseAcceleration.imag()))
           : Complex(Scalar(0.0), Scalar(0.0));
  const auto addPointMass = [&](double mass) {
    if (mass == 0.0) return;
    if constexpr (WithInertia) {
      B.addGram(mass, Ar, Ai);
    }
    if constexpr (WithBias) {
      h.noalias() += mass * (acceleration.real() * Ar + acceleration.imag() * Ai);
    }
  };
  for (int i = 0; i < n; ++i) {
    const NonlinearLinkTerms& L = arm.nonlinearTerms(i);
    const LinkParameters& link = arm.link(i);
    constexpr int FixedModes = NonlinearScratch<ArmT>::Modes;
    const int m = FixedModes != Eigen::Dynamic ? FixedModes : L.modes, o = L.offset;
    // the workspace's storage as this link's sizes (itself when the type fixes the mode count)
    const auto vec = [&](auto& x) -> decltype(auto) {
      if constexpr (FixedModes != Eigen::Dynamic) {
        return (x);
      } else if constexpr (locals) {
        x.resize(m);  // (stack storage: no allocation)
        return (x);
      } else {
        return x.head(m);
      }
    };
    const auto mat = [&](auto& x) -> decltype(auto) {
      if constexpr (FixedModes != Eigen::Dynamic) {
        return (x);
      } else if constexpr (locals) {
        x.resize(m, m);
        return (x);
      } else {
        return x.topLeftCorner(m, m);
      }
    };
    decltype(auto) d = vec(locals ? ownD : w.d);
    decltype(auto) Gd = vec(locals ? ownGd : w.Gd);
    decltype(auto) GxD = vec(locals ? ownGxD : w.GxD);
    decltype(auto) MphiD = vec(locals ? ownMphiD : w.MphiD);
    decltype(auto) tipGd = vec(locals ? ownTipGd : w.tipGd);
    decltype(auto) Ydd = vec(locals ? ownYdd : w.Ydd);
    decltype(auto) Pd = vec(locals ? ownPd : w.Pd);
    decltype(auto) Rdd = vec(locals ? ownRdd : w.Rdd);
    decltype(auto) RTdd = vec(locals ? ownRTdd : w.RTdd);
    decltype(auto) dd = vec(locals ? ownDd : w.dd);
    decltype(auto) GdRate = vec(locals ? ownGdRate : w.GdRate);
    decltype(auto) P = mat(locals ? ownP : w.P);
    decltype(auto) R = mat(locals ? ownR : w.R);
    decltype(auto) Y = mat(locals ? ownY : w.Y);
    a(i) += 1.0;
    alpha += q(i);
    if constexpr (WithBias) omega += qd(i);
    const Complex frame = i == 0 ? Complex(Scalar(1.0), Scalar(0.0)) : Complex::polar(alpha);
    // hub i sits at r_i (hub 1 at the fixed base) and turns with link i: its mass joins the
    // link's in the terms of r_i, its inertia the link's second moment
    const double baseMass = L.mass + (i > 0 ? link.hubMass : 0.0);

    d = q.segment(o, m);
    smallProduct(L.gbar, d, Gd, m);
    if constexpr (WithBias) dd = qd.segment(o, m);
    // P_kl = sum T4_{kb,ld} d_b d_d = integral(rho (G d)_k (G d)_l); R_ab = integral(rho phi_a
    // (G d)_b); Y = integral(rho y G)
    P.setZero();
    R.setZero();
    Y.setZero();
    for (int k = 0; k < m; ++k) {
      for (int b = 0; b < m; ++b) {
        Scalar r(0.0), y(0.0);
        for (int c = 0; c < m; ++c) {
          r += L.tensor3(k, b, c) * d(c);
          y += L.tensor3(c, k, b) * d(c);
        }
        R(k, b) = r;
        Y(k, b) = y;
      }
      for (int l = k; l < m; ++l) {
        Scalar p(0.0);
        for (int b = 0; b < m; ++b) {
          Scalar s(0.0);
          for (int c = 0; c < m; ++c) s += L.tensor4(k, b, l, c) * d(c);
          p += s * d(b);
        }
        P(k, l) = P(l, k) = p;
      }
    }
    // c = integral(rho w), in the link frame
    const Complex c(Scalar(L.first - 0.5 * d.dot(Gd)), mixedDot(L.phi1, d));
    smallProduct(L.gx, d, GxD, m);
    smallProduct(L.mphi, d, MphiD, m);
    smallProduct(P, d, Pd, m);  // (T4 contracted with d three times)

    if constexpr (WithInertia) {
      // integral(rho |w|^2)
      const Scalar second =
          L.second + link.hubInertia - d.dot(GxD) + d.dot(MphiD) + 0.25 * d.dot(Pd);
      const Complex Z = frame * c.turned();
      // (m + m_h) (Ar Ar^T + Ai Ai^T) + second a a^T + a g^T + g a^T as one rank-4 U V^T
      auto& U = locals ? ownU : w.U;
      auto& V = locals ? ownV : w.V;
      U.col(0) = Ar;
      U.col(1) = Ai;
      U.col(2) = asScalar<Scalar>(a);
      U.col(3) = Z.real() * Ar + Z.imag() * Ai;  // g
      V.col(0) = baseMass * Ar;
      V.col(1) = baseMass * Ai;
      V.col(2) = U.col(3) + second * U.col(2);
      V.col(3) = U.col(2);
      B.addProduct(U, V);
      for (int l = 0; l < m; ++l) {
        // integral(rho dw/d delta_l)
        const Complex W = frame * Complex(Scalar(-Gd(l)), Scalar(L.phi1(l)));
        // integral(rho Re(conj(i w) dw/d delta_l))
        const Scalar v = L.phix(l) - 0.5 * (R.row(l).dot(d)) + R.col(l).dot(d);
        Vector& column = locals ? ownColumn : w.column;
        column = W.real() * Ar + W.imag() * Ai + v * U.col(2);
        B.addColumnAndRow(o + l, column);
      }
      B.addBlock(o, m, asScalar<Scalar>(L.mphi) + P);
    }

    if constexpr (WithBias) {
      const Complex local = frame.conj() * acceleration;
      smallProduct(L.gbar, dd, GdRate, m);
      const Complex wRate(Scalar(-mixedDot(Gd, dd)),
                          Scalar(L.phi1.dot(dd)));  // integral(rho dw/dt)
      const double rateG = dd.dot(GdRate);
      const double omega2 = omega * omega;
      // integral(rho b), b = local - omega^2 w + 2 i omega dw/dt + d^2w/dt^2|_(qdd = 0)
      const Complex F = baseMass * local - omega2 * c + (2.0 * omega) * wRate.turned() -
                        Complex(Scalar(rateG), Scalar(0.0));
      // integral(rho Re(conj(i w) b))
      smallProduct(Y, dd, Ydd, m);
      const Scalar torque =
          dot(c.turned(), local) +
          2.0 * omega * (-mixedDot(GxD, dd) + 0.5 * mixedDot(Pd, dd) + mixedDot(MphiD, dd)) +
          mixedDot(Ydd, dd);
      const Complex Fb = frame * F;
      h.noalias() += Fb.real() * Ar + Fb.imag() * Ai + torque * asScalar<Scalar>(a);
      // integral(rho Re(conj(dw/d delta_l) b)) for link i's own deflections
      smallProduct(R, dd, Rdd, m);
      smallTransposedProduct(R, dd, RTdd, m);
      for (int l = 0; l < m; ++l) {
        Scalar s(0.0);  // sum T4_{lb,cd} d_b dd_c dd_d
        for (int b = 0; b < m; ++b) {
          double t = 0.0;
          for (int cc = 0; cc < m; ++cc) {
            double u = 0.0;
            for (int e = 0; e < m; ++e) u += L.tensor4(l, b, cc, e) * dd(e);
            t += u * dd(cc);
          }
          s += t * d(b);
        }
        const Scalar f = dot(Complex(Scalar(-Gd(l)), Scalar(L.phi1(l))), local) -
                         omega2 * (-GxD(l) + 0.5 * Pd(l) + MphiD(l)) +
                         2.0 * omega * (RTdd(l) - Rdd(l)) + s;
        h(o + l) += f;
      }
    }

    // the tip of link i: r_{i+1} = r_i + e^{i alpha_i} w_i(l_i)
    smallProduct(L.gtip, d, tipGd, m);
    const Complex wTip(Scalar(L.length - 0.5 * d.dot(tipGd)), mixedDot(L.tipValue, d));
    if constexpr (WithBias) {
      const Complex wTipRate(Scalar(-mixedDot(tipGd, dd)), Scalar(L.tipValue.dot(dd)));
      smallProduct(L.gtip, dd, GdRate, m);
      const double tipRateG = dd.dot(GdRate);
      acceleration += frame * ((-omega * omega) * wTip + (2.0 * omega) * wTipRate.turned() -
                               Complex(Scalar(tipRateG), Scalar(0.0)));
    }
    const Complex turn = frame * wTip.turned();
    Ar.noalias() += turn.real() * asScalar<Scalar>(a);
    Ai.noalias() += turn.imag() * asScalar<Scalar>(a);
    for (int j = 0; j < m; ++j) {
      const Complex W = frame * Complex(Scalar(-tipGd(j)), Scalar(L.tipValue(j)));
      Ar(o + j) += W.real();
      Ai(o + j) += W.imag();
      a(o + j) += L.tipSlope(j);
    }
    alpha += mixedDot(L.tipSlope, d);
    if constexpr (WithBias) omega += L.tipSlope.dot(dd);
  }
  const Payload& payload = arm.parameters().payload;
  addPointMass(payload.mass);
  if constexpr (WithInertia) {
    B.addOuter(payload.inertia, asScalar<Scalar>(a));
  }
}

/// nonlinearTermsInto on a workspace of its own (which allocates for run-time sizes).
template <bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class Inertia, class DerivedH>
void nonlinearTermsInto(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                        const Eigen::MatrixBase<DerivedV>& qd,
                        std::complex<double> baseAcceleration, Inertia&& B,
                        Eigen::MatrixBase<DerivedH>& h) noexcept(ArmT::Traits::fixedSize) {
  NonlinearWorkspace<ArmT, typename DerivedQ::Scalar> w(arm);
  nonlinearTermsInto<WithInertia, WithBias>(arm, w, q, qd, baseAcceleration,
                                            std::forward<Inertia>(B), h);
}

/// nonlinearTermsInto with B as a matrix, on a given workspace (allocates nothing).
template <bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class DerivedB, class DerivedH>
void nonlinearTerms(const ArmT& arm, NonlinearWorkspace<ArmT, typename DerivedQ::Scalar>& w,
                    const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                    std::complex<double> baseAcceleration, Eigen::MatrixBase<DerivedB>& B,
                    Eigen::MatrixBase<DerivedH>& h) noexcept {
  nonlinearTermsInto<WithInertia, WithBias>(arm, w, q, qd, baseAcceleration,
                                            FullInertia<DerivedB>{B}, h);
}
/// The same on a workspace of its own.
template <bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class DerivedB, class DerivedH>
void nonlinearTerms(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                    const Eigen::MatrixBase<DerivedV>& qd, std::complex<double> baseAcceleration,
                    Eigen::MatrixBase<DerivedB>& B,
                    Eigen::MatrixBase<DerivedH>& h) noexcept(ArmT::Traits::fixedSize) {
  NonlinearWorkspace<ArmT, typename DerivedQ::Scalar> w(arm);
  nonlinearTerms<WithInertia, WithBias>(arm, w, q, qd, baseAcceleration, B, h);
}

/// Generalised forces of a base acceleration a_base (= -g for gravity) at rest: sum J^T M a_base.
template <class ArmT, class DerivedQ, class DerivedG>
void nonlinearGravity(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                      Eigen::MatrixBase<DerivedG>& g) noexcept(ArmT::Traits::fixedSize) {
  const typename ArmT::Vector rest = ArmT::Vector::Zero(arm.coordinates());
  typename ArmT::Matrix unused;  // not written: no inertia requested
  nonlinearTerms<false, true>(arm, q, rest, -arm.gravity(), unused, g);
}

template <class ArmT, class DerivedQ>
std::complex<double> exactFirstMoment(const ArmT& arm,
                                      const Eigen::MatrixBase<DerivedQ>& q) noexcept;

/// First moment integral(p dm) of the nonlinear or geometrically exact arm (links, hubs 2..n,
/// payload), base frame.
template <class ArmT, class DerivedQ>
std::complex<double> nonlinearFirstMoment(const ArmT& arm,
                                          const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  if (arm.isGeometricallyExact()) return exactFirstMoment(arm, q);
  using Complex = std::complex<double>;
  Complex r(0.0, 0.0), P(0.0, 0.0);
  double alpha = 0.0;
  for (int i = 0; i < arm.links(); ++i) {
    const NonlinearLinkTerms& L = arm.nonlinearTerms(i);
    const int m = L.modes, o = L.offset;
    alpha += q(i);
    const Complex frame = std::polar(1.0, alpha);
    if (i > 0) P += arm.link(i).hubMass * r;
    double dGd = 0.0, tipDGd = 0.0;
    for (int j = 0; j < m; ++j) {
      for (int k = 0; k < m; ++k) {
        dGd += q(o + j) * L.gbar(j, k) * q(o + k);
        tipDGd += q(o + j) * L.gtip(j, k) * q(o + k);
      }
    }
    const Complex c(L.first - 0.5 * dGd, L.phi1.dot(q.segment(o, m)));
    P += L.mass * r + frame * c;
    r += frame * Complex(L.length - 0.5 * tipDGd, L.tipValue.dot(q.segment(o, m)));
    alpha += L.tipSlope.dot(q.segment(o, m));
  }
  P += arm.parameters().payload.mass * r;
  return P;
}

}  // namespace detail
}  // namespace flexlink

#include "flexlink/arm/exact_dynamics.hpp"
