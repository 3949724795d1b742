/// \file
/// B(q) and h(q, qd) of the first-order model by composite bodies: O(N^2) for B and O(N) for h
/// instead of the coefficient table's combinatorial growth, equal to the table to rounding.
///
/// The first-order B is the first-order part in the deflections of the B of an exact
/// kinematics E (inertia_terms.hpp): frames W_k = e^{i Theta_k} prod_{l<k} (1 + i y_l'(l_l)),
/// joints r_{k+1} = r_k + W_k (l_k + i y_k(l_k)), points p = r_k + W_k (x + i y_k(x)). Every
/// product of the expansion is truncated, and truncation is a ring homomorphism, so
///   B(theta, delta) = [B_E(theta, e delta)] at e = 1 with e^2 = 0,
/// i.e. B_E evaluated once in dual numbers. On the bodies k > l every Jacobian column of a
/// coordinate of link l (and theta_k on body k) is an affine field a0 + a1 p, so
///   B_ab = Re[conj(a0_a) a0_b M0 + conj(a0_a) a1_b P1 + conj(a1_a) a0_b conj(P1)
///          + conj(a1_a) a1_b P2]
/// with the composite moments (M0, P1 = integral p dm, P2 = integral |p|^2 dm) of the bodies
/// beyond both coordinates, plus the terms of each link's own modes and a constant: the
/// rotational inertias and the modal masses Z_l (|W_l|^2 Z_l with |W_l|^2 = prod (1 + s^2), whose
/// first-order part is 1).
///
/// h of the first-order model is not the first-order part of h_E: with F = B_E(q) qd at fixed qd
/// and T1 the first-order part in delta, Lagrange's equations give (derivation in
/// docs/models.md, "Composite-body evaluation")
///   h_theta = T1[h_E]_theta - delta^T (d^2 F / d delta^2)(theta, 0) delta',
///   h_delta = h_E(theta, 0)_delta + (d^2 F / d theta d delta)(theta, 0)[theta', delta],
/// where h_E = J^T M a_0 (a_0 the acceleration at qdd = 0) is found body by body in O(N), and
/// both second derivatives of F come from one O(N) evaluation in numbers with three nilpotent
/// parts (Tridual: a^2 = b^2 = c^2 = bc = 0, ab and ac kept).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <complex>
#include <type_traits>
#include <vector>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/core/planar.hpp"
#include "flexlink/core/sincos.hpp"

namespace flexlink {
namespace detail {

/// v + a e_a + b e_b + c e_c + ab e_a e_b + ac e_a e_c with e_a^2 = e_b^2 = e_c^2 = e_b e_c = 0:
/// first-order parts in three directions and the mixed second-order parts of a with b and of a
/// with c (a quotient of the polynomial ring, so products and compositions truncate exactly).
/// Default construction leaves the parts uninitialised (as for double: scratch arrays cost
/// nothing to create).
struct Tridual {
  double v, a, b, c, ab, ac;
  Tridual() = default;
  constexpr Tridual(double value)  // NOLINT: a constant
      : v(value), a(0.0), b(0.0), c(0.0), ab(0.0), ac(0.0) {}
  constexpr Tridual(double value, double da, double db, double dc, double dab, double dac)
      : v(value), a(da), b(db), c(dc), ab(dab), ac(dac) {}
  FLEXLINK_INLINE Tridual& operator+=(const Tridual& o) {
    v += o.v;
    a += o.a;
    b += o.b;
    c += o.c;
    ab += o.ab;
    ac += o.ac;
    return *this;
  }
  FLEXLINK_INLINE Tridual& operator-=(const Tridual& o) {
    v -= o.v;
    a -= o.a;
    b -= o.b;
    c -= o.c;
    ab -= o.ab;
    ac -= o.ac;
    return *this;
  }
  friend FLEXLINK_INLINE Tridual operator+(Tridual x, const Tridual& y) { return x += y; }
  friend FLEXLINK_INLINE Tridual operator-(Tridual x, const Tridual& y) { return x -= y; }
  friend FLEXLINK_INLINE Tridual operator-(const Tridual& x) {
    return {-x.v, -x.a, -x.b, -x.c, -x.ab, -x.ac};
  }
  friend FLEXLINK_INLINE Tridual operator*(const Tridual& x, const Tridual& y) {
    return {x.v * y.v,
            x.v * y.a + x.a * y.v,
            x.v * y.b + x.b * y.v,
            x.v * y.c + x.c * y.v,
            x.v * y.ab + x.a * y.b + x.b * y.a + x.ab * y.v,
            x.v * y.ac + x.a * y.c + x.c * y.a + x.ac * y.v};
  }
  friend FLEXLINK_INLINE Tridual operator*(double s, const Tridual& x) {
    return {s * x.v, s * x.a, s * x.b, s * x.c, s * x.ab, s * x.ac};
  }
  friend FLEXLINK_INLINE Tridual operator*(const Tridual& x, double s) { return s * x; }
  friend FLEXLINK_INLINE Tridual reciprocal(const Tridual& x) {
    const double r = 1.0 / x.v, r2 = r * r, r3 = 2.0 * r2 * r;
    return {r,
            -x.a * r2,
            -x.b * r2,
            -x.c * r2,
            -x.ab * r2 + x.a * x.b * r3,
            -x.ac * r2 + x.a * x.c * r3};
  }
};

/// The e_a e_b and e_a e_c parts of x y, without the rest of the product.
FLEXLINK_INLINE double abOf(const Tridual& x, const Tridual& y) {
  return x.v * y.ab + x.a * y.b + x.b * y.a + x.ab * y.v;
}
FLEXLINK_INLINE double acOf(const Tridual& x, const Tridual& y) {
  return x.v * y.ac + x.a * y.c + x.c * y.a + x.ac * y.v;
}

/// v + a e with e^2 = 0: the first-order part in one direction (B and h_E need no more).
/// (default construction: uninitialised, as Tridual)
struct Dual {
  double v, a;
  Dual() = default;
  constexpr Dual(double value) : v(value), a(0.0) {}  // NOLINT: a constant
  constexpr Dual(double value, double da) : v(value), a(da) {}
  FLEXLINK_INLINE Dual& operator+=(const Dual& o) {
    v += o.v;
    a += o.a;
    return *this;
  }
  FLEXLINK_INLINE Dual& operator-=(const Dual& o) {
    v -= o.v;
    a -= o.a;
    return *this;
  }
  friend FLEXLINK_INLINE Dual operator+(Dual x, const Dual& y) { return x += y; }
  friend FLEXLINK_INLINE Dual operator-(Dual x, const Dual& y) { return x -= y; }
  friend FLEXLINK_INLINE Dual operator-(const Dual& x) { return {-x.v, -x.a}; }
  friend FLEXLINK_INLINE Dual operator*(const Dual& x, const Dual& y) {
    return {x.v * y.v, x.v * y.a + x.a * y.v};
  }
  friend FLEXLINK_INLINE Dual operator*(double s, const Dual& x) { return {s * x.v, s * x.a}; }
  friend FLEXLINK_INLINE Dual operator*(const Dual& x, double s) { return s * x; }
  friend FLEXLINK_INLINE Dual reciprocal(const Dual& x) {
    const double r = 1.0 / x.v;
    return {r, -x.a * r * r};
  }
};

/// e^{i t} from the unit vector (c, s) of the value part of t.
FLEXLINK_INLINE Planar<Dual> turnOf(double c, double s, const Dual& t) {
  return {Dual(c, -s * t.a), Dual(s, c * t.a)};
}
FLEXLINK_INLINE Planar<Tridual> turnOf(double c, double s, const Tridual& t) {
  return {
      Tridual(c, -s * t.a, -s * t.b, -s * t.c, -s * t.ab - c * t.a * t.b,
              -s * t.ac - c * t.a * t.c),
      Tridual(s, c * t.a, c * t.b, c * t.c, c * t.ab - s * t.a * t.b, c * t.ac - s * t.a * t.c)};
}

/// x d for a d linear in the deflections (only its e_a and e_b parts, Dual: e part, nonzero):
/// the same number as x * d with the products of d's zero parts left out.
FLEXLINK_INLINE Tridual timesDeflection(const Tridual& x, const Tridual& d) {
  return {0.0, x.v * d.a, x.v * d.b, 0.0, x.a * d.b + x.b * d.a, x.c * d.a};
}
FLEXLINK_INLINE Dual timesDeflection(const Dual& x, const Dual& d) { return {0.0, x.v * d.a}; }
template <class S>
FLEXLINK_INLINE Planar<S> timesDeflection(const Planar<S>& z, const S& d) {
  return {timesDeflection(z.x, d), timesDeflection(z.y, d)};
}

/// x y for x, y both linear in the deflections: only e_a e_b survives (Dual: zero).
FLEXLINK_INLINE Tridual deflectionProduct(const Tridual& x, const Tridual& y) {
  return {0.0, 0.0, 0.0, 0.0, x.a * y.b + x.b * y.a, 0.0};
}
FLEXLINK_INLINE Dual deflectionProduct(const Dual&, const Dual&) { return Dual(0.0); }

/// sum_j c_j d_j for deflections d_j with only e_a and e_b parts (Dual: only e): those parts
/// alone are summed, value() is the number in S (the products with the zero parts, which the
/// compiler must keep, are not formed).
template <class S>
struct DeflectionSum;
template <>
struct DeflectionSum<Tridual> {
  double a = 0.0, b = 0.0;
  FLEXLINK_INLINE void add(double c, const Tridual& d) {
    a += c * d.a;
    b += c * d.b;
  }
  FLEXLINK_INLINE Tridual value() const { return {0.0, a, b, 0.0, 0.0, 0.0}; }
};
template <>
struct DeflectionSum<Dual> {
  double a = 0.0;
  FLEXLINK_INLINE void add(double c, const Dual& d) { a += c * d.a; }
  FLEXLINK_INLINE Dual value() const { return {0.0, a}; }
};

/// Storage of Capacity elements (std::vector when the capacity is known only at run time).
template <class T, int Capacity>
using CompositeStore =
    std::conditional_t<Capacity == Eigen::Dynamic, std::vector<T>,
                       std::array<T, static_cast<std::size_t>(Capacity > 0 ? Capacity : 1)>>;
template <class T, int Capacity>
void sizeStore(CompositeStore<T, Capacity>& store, int size) {
  if constexpr (Capacity == Eigen::Dynamic) store.resize(static_cast<std::size_t>(size));
}

/// The first-order part (value and e) of a kinematics number: itself for Dual, the (v, a)
/// parts of a Tridual, which Tridual arithmetic forms exactly as Dual arithmetic does (so B and
/// h_E read the Tridual kinematics of h without a Dual pass of their own).
FLEXLINK_INLINE Dual firstOrder(const Dual& x) { return x; }
FLEXLINK_INLINE Dual firstOrder(const Tridual& x) { return {x.v, x.a}; }
template <class S>
FLEXLINK_INLINE Planar<Dual> firstOrder(const Planar<S>& z) {
  return {firstOrder(z.x), firstOrder(z.y)};
}

/// Positions of the kinematics E and the body moments at one (theta, delta), in scalars S
/// (Dual or Tridual).
template <class ArmT, class S>
struct CompositeKinematics {
  using C = Planar<S>;
  static constexpr int NC = ArmT::Traits::coordinates, L = ArmT::Traits::links;
  static constexpr int L1 = L == Eigen::Dynamic ? Eigen::Dynamic : L + 1;
  CompositeStore<C, L> W, C1, P1;          // frame, integral rho dm, integral p dm of body k
  CompositeStore<C, L1> r;                 // r_1..r_{n+1}
  CompositeStore<S, L> slope, tip, Q, P2;  // y_k'(l_k), y_k(l_k), integral |rho|^2 dm,
                                           // integral |p|^2 dm
  // per deflection coordinate c (index c - n): integral p phi dm, (Z delta)_j, and delta
  // itself in S
  CompositeStore<C, NC> pPhi;
  CompositeStore<S, NC> zDelta, delta;
  // per coordinate: the affine field a0 + a1 p of its Jacobian column on the bodies from
  // start on (theta_j: i (p - r_j), start j; delta_lj: i W_l phi_j(l_l) + lambda (p - r_{l+1}),
  // start l + 1, with lambda = (d W_k / d delta_lj) / W_k, the same for every k > l), its
  // first-order parts (B's; h's momentum forms the angles' from r and the modes' from tipTurn)
  CompositeStore<Planar<Dual>, NC> a0, a1;
  CompositeStore<int, NC> start;
  // per link k: i / (1 + i s_k), the turn of the frames beyond k per unit tip slope, and that
  // times r_{k+1}; the field of mode (k, j) is phi_j(l_k) (i W_k, 0) + phi_j'(l_k) (-tipTurnR_k,
  // tipTurn_k), so sums over a link's modes need only its tip value and slope rates
  CompositeStore<C, L> tipTurn, tipTurnR;

  explicit CompositeKinematics(const ArmT& arm) {
    const int n = arm.links(), M = arm.coordinates() - n;
    sizeStore<C, L>(W, n);
    sizeStore<C, L>(C1, n);
    sizeStore<C, L>(P1, n);
    sizeStore<C, L1>(r, n + 1);
    sizeStore<S, L>(slope, n);
    sizeStore<S, L>(tip, n);
    sizeStore<S, L>(Q, n);
    sizeStore<S, L>(P2, n);
    sizeStore<C, NC>(pPhi, M);
    sizeStore<S, NC>(zDelta, M);
    sizeStore<S, NC>(delta, M);
    sizeStore<Planar<Dual>, NC>(a0, arm.coordinates());
    sizeStore<Planar<Dual>, NC>(a1, arm.coordinates());
    sizeStore<int, NC>(start, arm.coordinates());
    sizeStore<C, L>(tipTurn, n);
    sizeStore<C, L>(tipTurnR, n);
  }

  /// At angles Theta_k = angle(k) (cumulative, as S) whose value parts have the unit
  /// vectors unit[k] = e^{i Theta_k}, and deflections deltaOf(c) (c = n..N-1, as S), which
  /// must have only e_a and e_b parts (Dual: only the e part), as both callers' do.
  template <class Units, class Angle, class Delta>
  void compute(const ArmT& arm, const Units& unit, Angle&& angle, Delta&& deltaOf) {
    const int n = arm.links();
    C rotation(S(1.0), S(0.0));  // prod_{l<k} (1 + i y_l')
    r[0] = C(S(0.0), S(0.0));
    // Products with a factor linear in the deflections (d = sum c_j delta_j: s, y(l), V delta,
    // Z delta) skip that factor's zero parts (timesDeflection; z w = z.x + i z.y for real parts
    // of constants); products of two such factors keep only e_a e_b.
    for (int k = 0; k < n; ++k) {
      const CompositeLinkTerms& T = arm.compositeTerms(k);
      const int m = T.modes, o = T.offset - n;
      const C turn = turnOf(unit[k].real(), unit[k].imag(), angle(k));
      const C frame = turn * rotation, iW = frame.turned();
      W[k] = frame;
      a0[k] = firstOrder(-(r[k].turned()));  // theta_k: i (p - r_k)
      a1[k] = Planar<Dual>(Dual(0.0), Dual(1.0));
      start[k] = k;
      DeflectionSum<S> slopeSum, tipSum, vSum;
      for (int j = 0; j < m; ++j) {
        const S d = deltaOf(T.offset + j);
        delta[o + j] = d;
        slopeSum.add(T.tipSlope(j), d);
        tipSum.add(T.tipValue(j), d);
        vSum.add(T.v(j), d);
      }
      const S s = slopeSum.value(), tipY = tipSum.value(), vDelta = vSum.value();
      S zz(0.0);
      for (int j = 0; j < m; ++j) {
        DeflectionSum<S> z;
        for (int l = 0; l < m; ++l) z.add(T.z(j, l), delta[o + l]);
        zDelta[o + j] = z.value();
        zz += deflectionProduct(zDelta[o + j], delta[o + j]);
      }
      slope[k] = s;
      tip[k] = tipY;
      C1[k] = C(S(T.first), vDelta);
      Q[k] = T.second + zz;
      const C frameC1 = T.first * frame + timesDeflection(iW, vDelta);  // W (M1 + i V delta)
      P1[k] = T.mass * r[k] + frameC1;
      const C rw = r[k].conj() * frameC1;
      P2[k] = T.mass * dot(r[k], r[k]) + 2.0 * rw.x + dot(frame, frame) * Q[k];
      // lambda_j = i phi_j' / (1 + i s) = phi_j' (s + i) / (1 + s^2)
      const S inverse = reciprocal(1.0 + deflectionProduct(s, s));
      const C lambdaUnit(timesDeflection(inverse, s), inverse);
      for (int j = 0; j < m; ++j) {
        // r_k V_j + W (w_j + i (Z delta)_j)
        pPhi[o + j] = T.v(j) * r[k] + T.w(j) * frame + timesDeflection(iW, zDelta[o + j]);
      }
      r[k + 1] = r[k] + T.length * frame + timesDeflection(iW, tipY);
      rotation = rotation + timesDeflection(rotation.turned(), s);  // (1 + i s)
      // delta_kj: i W_k phi_j(l_k) + lambda_j (p - r_{k+1})
      const C unitR = lambdaUnit * r[k + 1];
      tipTurn[k] = lambdaUnit;
      tipTurnR[k] = unitR;
      const Planar<Dual> iW1 = firstOrder(iW), unitR1 = firstOrder(unitR),
                         turn1 = firstOrder(lambdaUnit);
      for (int j = 0; j < m; ++j) {
        const int c = T.offset + j;
        a0[c] = T.tipValue(j) * iW1 - T.tipSlope(j) * unitR1;
        a1[c] = T.tipSlope(j) * turn1;  // lambda
        start[c] = k + 1;
      }
    }
  }
};

/// Re(a b) for planar a, b.
template <class S>
FLEXLINK_INLINE S realProduct(const Planar<S>& a, const Planar<S>& b) {
  return a.x * b.x - a.y * b.y;
}

/// Which entries of compositeInertia's two products are B's (start(c): the first body that
/// coordinate c moves, theta_k body k and the modes of link l body l + 1): upperPart 1 where
/// start(a) < start(b), 0.5 where equal; lowerPart 1 where start(a) > start(b); 0 elsewhere.
/// Rows are padded to whole SIMD packets for fixed sizes (NP), the padding 0.
template <class ArmT>
struct CompositeMasks {
  static constexpr int NC = ArmT::Traits::coordinates;
  static constexpr int NP = NC == Eigen::Dynamic ? Eigen::Dynamic : (NC + 3) / 4 * 4;
  static int paddedRows(const ArmT& arm) noexcept {
    return NP == Eigen::Dynamic ? arm.coordinates() : NP;
  }
  /// The coordinates with a body beyond them (all but the last link's modes, which come last):
  /// the only columns of the products, and the only rows of the upper one, that B needs (NU,
  /// padded UP).
  static constexpr int NU =
      NC == Eigen::Dynamic ? Eigen::Dynamic : NC - (ArmT::Traits::lastLinkBlock - 1);
  static constexpr int UP = NU == Eigen::Dynamic ? Eigen::Dynamic : (NU + 3) / 4 * 4;
  static int moving(const ArmT& arm) noexcept {
    return arm.coordinates() - arm.modes(arm.links() - 1);
  }
  static int paddedMoving(const ArmT& arm) noexcept {
    return UP == Eigen::Dynamic ? moving(arm) : UP;
  }
  Eigen::Matrix<double, NP, NC> upperPart, lowerPart;
  explicit CompositeMasks(const ArmT& arm)
      : upperPart(Eigen::Matrix<double, NP, NC>::Zero(paddedRows(arm), arm.coordinates())),
        lowerPart(Eigen::Matrix<double, NP, NC>::Zero(paddedRows(arm), arm.coordinates())) {
    const int n = arm.links(), N = arm.coordinates();
    // (no storage: for fixed sizes this runs at the first evaluation, which allocates nothing)
    const auto start = [&](int c) {
      int l = 0;
      while (c >= n && c >= arm.offset(l) + arm.modes(l)) ++l;
      return c < n ? c : l + 1;
    };
    for (int b = 0; b < N; ++b) {
      for (int a = 0; a < N; ++a) {
        const int sa = start(a), sb = start(b);
        upperPart(a, b) = sa < sb ? 1.0 : sa == sb ? 0.5 : 0.0;
        lowerPart(a, b) = sa > sb ? 1.0 : 0.0;
      }
    }
  }
};
struct NoMasks {
  template <class ArmT>
  explicit NoMasks(const ArmT&) noexcept {}
};

/// Everything a composite-body evaluation computes, sized once for an arm (no allocation
/// afterwards, also for run-time sizes).
template <class ArmT>
struct CompositeScratch {
  using C = Planar<Tridual>;
  static constexpr int NC = ArmT::Traits::coordinates, L = ArmT::Traits::links;
  using D = Planar<Dual>;
  CompositeKinematics<ArmT, Dual> first;          // at (theta, e delta): B alone (without h)
  CompositeKinematics<ArmT, Tridual> kinematics;  // at (theta + c theta', a delta + b delta')
  CompositeStore<std::complex<double>, L> unit;   // e^{i Theta_k}
  CompositeStore<double, L> Theta, ThetaRate;
  // per body: field sums (momentum), joint accelerations and frame rates (h_E), composite sums
  CompositeStore<C, L> fieldA, fieldB, sumA, sumB;
  CompositeStore<D, L> rdd, Gamma, Omega, sumAd, sumBd;
  CompositeStore<double, NC> H;  // h_E: value + e parts (angles), value parts (deflections)
  CompositeStore<double, NC> F;  // second-order parts of B_E qd (compositeMomentum)
  // compositeInertia's products, per coordinate c: fields (u0; u1), the value and e parts of
  // (a0, a1) as real 4-vectors; rowsT (u0 + u1; u0) and ownT (the own-mode row of a
  // deflection, zero for an angle) as rows, padded to whole SIMD packets for fixed sizes;
  // moments (R0 u0; R0 u1 + R1 u0) with R0 + e R1 the bodies start(c).. as a 4 x 4 form
  static constexpr int NP = CompositeMasks<ArmT>::NP;
  Eigen::Matrix<double, 8, NC> fields, moments;
  Eigen::Matrix<double, NP, 8> rowsT, ownT;
  Eigen::Matrix<double, NP, NC> upper, lower;  // rowsT moments and ownT fields
  CompositeStore<Eigen::Matrix4d, L> R0, R1;   // composite moments of bodies K.. as 4x4 forms
  // the masks of the arm (fixed sizes: one per type, their layout is the type's)
  std::conditional_t<ArmT::Traits::fixedSize, NoMasks, CompositeMasks<ArmT>> ownMasks;
  const CompositeMasks<ArmT>& masks(const ArmT& arm) const noexcept {
    if constexpr (ArmT::Traits::fixedSize) {
      static const CompositeMasks<ArmT> shared(arm);
      return shared;
    } else {
      return ownMasks;
    }
  }

  explicit CompositeScratch(const ArmT& arm)
      : first(arm),
        kinematics(arm),
        fields(8, arm.coordinates()),
        moments(8, arm.coordinates()),
        rowsT(CompositeMasks<ArmT>::paddedRows(arm), 8),
        ownT(CompositeMasks<ArmT>::paddedRows(arm), 8),
        upper(CompositeMasks<ArmT>::paddedRows(arm), arm.coordinates()),
        lower(CompositeMasks<ArmT>::paddedRows(arm), arm.coordinates()),
        ownMasks(arm) {
    const int n = arm.links(), N = arm.coordinates();
    // the rows that compositeInertia does not write: padding, and the angles' own-mode rows
    const int rows = CompositeMasks<ArmT>::paddedRows(arm);
    rowsT.bottomRows(rows - N).setZero();
    ownT.topRows(n).setZero();
    ownT.bottomRows(rows - N).setZero();
    // the columns of the last link's modes: zero, never written (compositeInertia writes the
    // rest of upper and the part of lower that it reads at every call)
    upper.rightCols(N - CompositeMasks<ArmT>::moving(arm)).setZero();
    sizeStore<std::complex<double>, L>(unit, n);
    sizeStore<double, L>(Theta, n);
    sizeStore<double, L>(ThetaRate, n);
    for (auto* store : {&fieldA, &fieldB, &sumA, &sumB}) sizeStore<C, L>(*store, n);
    for (auto* store : {&rdd, &Gamma, &Omega, &sumAd, &sumBd}) sizeStore<D, L>(*store, n);
    sizeStore<double, NC>(H, N);
    sizeStore<double, NC>(F, N);
    sizeStore<Eigen::Matrix4d, L>(R0, n);
    sizeStore<Eigen::Matrix4d, L>(R1, n);
  }
};

/// The second-order parts of F = B_E(q) x for a fixed x at the kinematics of the scratch, into
/// `out`: the e_a e_b part for the joint angles (rows c < n), the e_a e_c part for the
/// deflections (the only parts h needs).
template <class ArmT, class DerivedX, class Out>
void compositeMomentum(const ArmT& arm, CompositeScratch<ArmT>& s,
                       const Eigen::MatrixBase<DerivedX>& x, Out& out) noexcept {
  using C = Planar<Tridual>;
  const CompositeKinematics<ArmT, Tridual>& k = s.kinematics;
  const int n = arm.links();
  const C zero(Tridual(0.0), Tridual(0.0));
  C a = zero, b = zero;  // the velocity field a + b p of the columns acting on this body
  for (int body = 0; body < n; ++body) {
    a += x(body) * -(k.r[body].turned());  // theta_body: i (p - r_body)
    b.y += Tridual(x(body));
    if (body > 0) {  // the modes of link l = body - 1, through its tip value and slope rates
      const int l = body - 1;
      const CompositeLinkTerms& T = arm.compositeTerms(l);
      double tipRate = 0.0, slopeRate = 0.0;
      for (int j = 0; j < T.modes; ++j) {
        tipRate += T.tipValue(j) * x(T.offset + j);
        slopeRate += T.tipSlope(j) * x(T.offset + j);
      }
      a += tipRate * k.W[l].turned() - slopeRate * k.tipTurnR[l];
      b += slopeRate * k.tipTurn[l];
    }
    s.fieldA[body] = a;
    s.fieldB[body] = b;
  }
  C sumL = zero, sumH = zero;  // integral v dm and integral conj(p) v dm from body on
  for (int body = n - 1; body >= 0; --body) {
    const CompositeLinkTerms& T = arm.compositeTerms(body);
    double ownV = 0.0;
    C ownP = zero;
    for (int j = 0; j < T.modes; ++j) {
      const double xj = x(T.offset + j);
      ownV += T.v(j) * xj;
      ownP += xj * k.pPhi[T.offset + j - n].conj();
    }
    const C iW = k.W[body].turned();
    sumL += T.mass * s.fieldA[body] + s.fieldB[body] * k.P1[body] + ownV * iW;
    sumH += s.fieldA[body] * k.P1[body].conj() + k.P2[body] * s.fieldB[body] + iW * ownP;
    s.sumA[body] = sumL;
    s.sumB[body] = sumH;
  }
  // F_c = Re[conj(a0_c) sumA_K + conj(a1_c) sumB_K], K = start(c): for the angles (K = c,
  // a0 = -i r_c, a1 = i)
  for (int c = 0; c < n; ++c) {
    const C al = -(k.r[c].turned());
    out[c] = abOf(al.x, s.sumA[c].x) + abOf(al.y, s.sumA[c].y) + s.sumB[c].y.ab;
  }
  // for the modes of link l (K = l + 1), linear in the fields: the parts of the tip translation
  // (i W_l, 0) and the tip rotation (-tipTurnR_l, tipTurn_l) formed once per link
  for (int l = 0; l < n; ++l) {
    const CompositeLinkTerms& T = arm.compositeTerms(l);
    double along = 0.0, turning = 0.0;
    if (l + 1 < n) {
      const C iW = k.W[l].turned(), &R = k.tipTurnR[l], &U = k.tipTurn[l];
      const C &A = s.sumA[l + 1], &Bs = s.sumB[l + 1];
      along = acOf(iW.x, A.x) + acOf(iW.y, A.y);
      turning = acOf(U.x, Bs.x) + acOf(U.y, Bs.y) - acOf(R.x, A.x) - acOf(R.y, A.y);
    }
    for (int j = 0; j < T.modes; ++j) {
      out[T.offset + j] = T.tipValue(j) * along + T.tipSlope(j) * turning;
    }
  }
  for (int l = 0; l < n; ++l) {  // the own modes of link l on its body (deflection rows):
    // Re[conj(i W) (V_j a + b pPhi_j + (Z x)_j i W)], its e_a e_c part, with the factors that
    // do not depend on j formed once; the last term is |W|^2 (Z x)_j, and |W|^2 =
    // prod (1 + s^2) has no e_a e_c part
    const CompositeLinkTerms& T = arm.compositeTerms(l);
    const C ciW = k.W[l].turned().conj();
    const C rotated = ciW * s.fieldB[l];
    const double fieldPart = acOf(ciW.x, s.fieldA[l].x) - acOf(ciW.y, s.fieldA[l].y);
    for (int j = 0; j < T.modes; ++j) {
      const C& p = k.pPhi[T.offset + j - n];
      out[T.offset + j] += T.v(j) * fieldPart + acOf(rotated.x, p.x) - acOf(rotated.y, p.y);
    }
  }
}

/// h_E = J^T M a_0 (a_0: accelerations at qdd = 0) at kinematics k, rates qd, as h needs it:
/// its value + e parts for the angles (T1[h_E] at e = 1), its value parts for the deflections.
template <class ArmT, class S, class DerivedV, class Out>
void compositeAccelerationForces(const ArmT& arm, CompositeScratch<ArmT>& s,
                                 const CompositeKinematics<ArmT, S>& k,
                                 const Eigen::MatrixBase<DerivedV>& qd, Out& out) noexcept {
  using C = Planar<Dual>;
  const int n = arm.links();
  const C zero(Dual(0.0), Dual(0.0));
  // Omega_k = W_k' / W_k = i Theta_k' + sum_{l<k} i s_l' / (1 + i s_l), its rate at qdd = 0
  // sum_{l<k} s_l'^2 / (1 + i s_l)^2, and the joint accelerations r_k''
  C omega = zero, omegaRate = zero, acceleration = zero;
  double angleRate = 0.0;
  for (int body = 0; body < n; ++body) {
    const CompositeLinkTerms& T = arm.compositeTerms(body);
    angleRate += qd(body);
    const C total = omega + C(Dual(0.0), Dual(angleRate));
    s.Omega[body] = total;
    s.Gamma[body] = total * total + omegaRate;
    s.rdd[body] = acceleration;
    double tipRate = 0.0, slopeRate = 0.0;
    for (int j = 0; j < T.modes; ++j) {
      tipRate += T.tipValue(j) * qd(T.offset + j);
      slopeRate += T.tipSlope(j) * qd(T.offset + j);
    }
    // r_{k+1}'' = r_k'' + W_k (Gamma rho(l) + 2 i Omega y'(l))
    const C rho(Dual(T.length), firstOrder(k.tip[body]));
    acceleration +=
        firstOrder(k.W[body]) * (s.Gamma[body] * rho + (2.0 * tipRate) * total.turned());
    // 1 / (1 + i s) = (1 - i s) / (1 + s^2)
    const Dual slope = firstOrder(k.slope[body]), inverse = reciprocal(1.0 + slope * slope);
    const C unit(inverse, -(slope * inverse));
    omega += slopeRate * unit.turned();  // i s' / (1 + i s)
    omegaRate += (slopeRate * slopeRate) * (unit * unit);
  }
  C sumA = zero, sumG = zero;  // integral a_0 dm and integral conj(p) a_0 dm from body on
  for (int body = n - 1; body >= 0; --body) {
    const CompositeLinkTerms& T = arm.compositeTerms(body);
    const int o = T.offset - n;
    double vRate = 0.0;
    C rhoRate = zero;  // integral conj(rho) y' dm
    for (int j = 0; j < T.modes; ++j) {
      const double dj = qd(T.offset + j);
      vRate += T.v(j) * dj;
      rhoRate += dj * C(Dual(T.w(j)), -firstOrder(k.zDelta[o + j]));
    }
    const C W = firstOrder(k.W[body]), C1 = firstOrder(k.C1[body]);
    const C twoOmegaI = 2.0 * s.Omega[body].turned();
    const C A0 = T.mass * s.rdd[body] + W * (s.Gamma[body] * C1 + vRate * twoOmegaI);
    // (conj(W) W = |W|^2 = 1 at first order)
    const C G = firstOrder(k.r[body]).conj() * A0 + W.conj() * (s.rdd[body] * C1.conj()) +
                firstOrder(k.Q[body]) * s.Gamma[body] + twoOmegaI * rhoRate;
    sumA += A0;
    sumG += G;
    s.sumAd[body] = sumA;
    s.sumBd[body] = sumG;
  }
  // rows of the angles: value and e parts (h_theta takes T1[h_E]); rows of the deflections:
  // the value part, h_E at delta = 0
  for (int c = 0; c < n; ++c) {  // (K = start(c) = c)
    const Dual e =
        realProduct(k.a0[c].conj(), s.sumAd[c]) + realProduct(k.a1[c].conj(), s.sumBd[c]);
    out[c] = e.v + e.a;
  }
  for (int l = 0; l < n; ++l) {  // the modes of link l (K = l + 1) as in compositeMomentum
    const CompositeLinkTerms& T = arm.compositeTerms(l);
    double along = 0.0, turning = 0.0;
    if (l + 1 < n) {
      const C iW = firstOrder(k.W[l]).turned();
      const C R = firstOrder(k.tipTurnR[l]), U = firstOrder(k.tipTurn[l]);
      along = realProduct(iW.conj(), s.sumAd[l + 1]).v;
      turning = (realProduct(U.conj(), s.sumBd[l + 1]) - realProduct(R.conj(), s.sumAd[l + 1])).v;
    }
    for (int j = 0; j < T.modes; ++j) {
      out[T.offset + j] = T.tipValue(j) * along + T.tipSlope(j) * turning;
    }
  }
  // each link's own modes on its body: Re[conj(i W) (V_j r'' + W (Gamma (w_j + i (Z delta)_j) +
  // 2 i Omega (Z delta')_j))]; conj(i W) W = -i |W|^2 = -i at first order, and at delta = 0
  // Gamma is real and Omega imaginary (the frames turn at Theta' alone) and Z delta = 0, so
  // only V_j Re[conj(i W) r''] is left
  for (int l = 0; l < n; ++l) {
    const CompositeLinkTerms& T = arm.compositeTerms(l);
    const double along = realProduct(firstOrder(k.W[l]).turned().conj(), s.rdd[l]).v;
    for (int j = 0; j < T.modes; ++j) out[T.offset + j] += T.v(j) * along;
  }
}

/// The first-order B from kinematics at (theta, e delta): the value and e parts of B_E summed.
/// Entry (a, b) with start(a) <= start(b) is (u0 + e u1)_a^T (R0 + e R1) (u0 + e u1)_b at e = 1
/// without the e^2 term, R0 + e R1 the 4 x 4 form of the composite moments of bodies
/// start(b)..n-1: (u0 + u1; u0)_a . (R0 u0; R0 u1 + R1 u0)_b. With start(a) > start(b) and a
/// a mode of link l, the own-mode terms of body l add own_a . (u0; u1)_b. Both are dense
/// products of 8-row matrices masked at setup to their triangles (T), and B = T + T^T.
template <class ArmT, class S, class DerivedB>
void compositeInertia(const ArmT& arm, CompositeScratch<ArmT>& s,
                      const CompositeKinematics<ArmT, S>& k,
                      Eigen::MatrixBase<DerivedB>& B) noexcept {
  using C = Planar<Dual>;
  const int n = arm.links(), N = arm.coordinates();
  B.derived().resize(N, N);
  for (int c = 0; c < N; ++c) {
    const auto& a = k.a0[c];
    const auto& b = k.a1[c];
    s.fields.col(c) << a.x.v, a.y.v, b.x.v, b.y.v, a.x.a, a.y.a, b.x.a, b.y.a;
    s.rowsT.row(c) << a.x.v + a.x.a, a.y.v + a.y.a, b.x.v + b.x.a, b.y.v + b.y.a, a.x.v, a.y.v,
        b.x.v, b.y.v;
  }
  double mass = 0.0;
  C P1(Dual(0.0), Dual(0.0));
  Dual P2(0.0);
  const auto form = [](double m, double pr, double pi, double p2) {
    Eigen::Matrix4d R;
    R << m, 0.0, pr, -pi, 0.0, m, pi, pr, pr, pi, p2, 0.0, -pi, pr, 0.0, p2;
    return R;
  };
  for (int K = n - 1; K >= 0; --K) {
    mass += arm.compositeTerms(K).mass;
    P1 += firstOrder(k.P1[K]);
    P2 += firstOrder(k.P2[K]);
    s.R0[K] = form(mass, P1.x.v, P1.y.v, P2.v);
    s.R1[K] = form(0.0, P1.x.a, P1.y.a, P2.a);
  }
  using Masks = CompositeMasks<ArmT>;
  const int U = Masks::moving(arm), UP = Masks::paddedMoving(arm);
  for (int c = 0; c < U; ++c) {  // (the last link's modes have no body beyond them)
    const int K = k.start[c];
    eigen_assert(K < n);
    const auto u0 = s.fields.col(c).template head<4>();
    const auto u1 = s.fields.col(c).template tail<4>();
    s.moments.col(c).template head<4>().noalias() = s.R0[K] * u0;
    s.moments.col(c).template tail<4>().noalias() = s.R0[K] * u1 + s.R1[K] * u0;
  }
  // each link's own modes on its body: the row conj(i W_l) (V_j, integral p phi_j dm), value
  // + e and value parts
  for (int l = 0; l < n; ++l) {
    const CompositeLinkTerms& T = arm.compositeTerms(l);
    const C ciW = firstOrder(k.W[l]).turned().conj();
    for (int j = 0; j < T.modes; ++j) {
      const C c = T.v(j) * ciW, d = ciW * firstOrder(k.pPhi[T.offset + j - n]);
      s.ownT.row(T.offset + j) << c.x.v + c.x.a, -c.y.v - c.y.a, d.x.v + d.x.a, -d.y.v - d.y.a,
          c.x.v, -c.y.v, d.x.v, -d.y.v;
    }
  }
  // only the columns of the moving coordinates (the rest of T is zero) and, for the upper
  // product, only their rows (the last link's modes never have start(a) <= start(b) there)
  auto upper = s.upper.template leftCols<Masks::NU>(U);
  upper.template topRows<Masks::UP>(UP).noalias() =
      s.rowsT.template topRows<Masks::UP>(UP).lazyProduct(
          s.moments.template leftCols<Masks::NU>(U));
  auto lower = s.lower.template leftCols<Masks::NU>(U);
  lower.noalias() = s.ownT.lazyProduct(s.fields.template leftCols<Masks::NU>(U));
  // T: below row UP only the lower part (upperPart is zero there), so that nothing of an
  // earlier call's upper product is read
  const Masks& mask = s.masks(arm);
  const int rows = Masks::paddedRows(arm);
  constexpr int below = Masks::NP == Eigen::Dynamic ? Eigen::Dynamic : Masks::NP - Masks::UP;
  upper.template topRows<Masks::UP>(UP) =
      mask.upperPart.template block<Masks::UP, Masks::NU>(0, 0, UP, U)
          .cwiseProduct(upper.template topRows<Masks::UP>(UP)) +
      mask.lowerPart.template block<Masks::UP, Masks::NU>(0, 0, UP, U)
          .cwiseProduct(lower.template topRows<Masks::UP>(UP));
  upper.template bottomRows<below>(rows - UP) =
      mask.lowerPart.template block<below, Masks::NU>(UP, 0, rows - UP, U)
          .cwiseProduct(lower.template bottomRows<below>(rows - UP));
  B.noalias() = s.upper.topRows(N) + s.upper.topRows(N).transpose() + arm.constantInertia();
}

/// B(q) and/or h(q, qd) of the first-order model by composite bodies, with a sized scratch.
template <bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class DerivedB, class DerivedH>
void compositeTerms(const ArmT& arm, CompositeScratch<ArmT>& s,
                    const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                    Eigen::MatrixBase<DerivedB>& B, Eigen::MatrixBase<DerivedH>& h) noexcept {
  const int n = arm.links(), N = arm.coordinates();
  double angle = 0.0, angleRate = 0.0;
  for (int j = 0; j < n; ++j) {  // the only trigonometry
    angle += q(j);
    s.Theta[j] = angle;
    double sine, cosine;
    sinCos(angle, sine, cosine);
    s.unit[j] = {cosine, sine};
    if constexpr (WithBias) {
      angleRate += qd(j);
      s.ThetaRate[j] = angleRate;
    }
  }
  if constexpr (WithBias) {
    // F = B_E qd once at (theta + c theta', a delta + b delta'): its e_a e_b part is
    // delta^T d2F/ddelta2 delta' and its e_a e_c part theta'^T d2F/dtheta ddelta delta; its
    // (v, a) parts are the kinematics at (theta, e delta), which B and h_E read (firstOrder)
    s.kinematics.compute(
        arm, s.unit, [&](int j) { return Tridual(s.Theta[j], 0.0, 0.0, s.ThetaRate[j], 0.0, 0.0); },
        [&](int c) { return Tridual(0.0, q(c), qd(c), 0.0, 0.0, 0.0); });
    if constexpr (WithInertia) compositeInertia(arm, s, s.kinematics, B);
    compositeAccelerationForces(arm, s, s.kinematics, qd, s.H);
    compositeMomentum(arm, s, qd, s.F);
    h.derived().resize(N);
    for (int c = 0; c < n; ++c) h(c) = s.H[c] - s.F[c];
    for (int c = n; c < N; ++c) h(c) = s.H[c] + s.F[c];
  } else {
    s.first.compute(
        arm, s.unit, [&](int j) { return Dual(s.Theta[j]); },
        [&](int c) { return Dual(0.0, q(c)); });
    if constexpr (WithInertia) compositeInertia(arm, s, s.first, B);
  }
}

/// The same with a scratch of its own (allocates for run-time sizes).
template <bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class DerivedB, class DerivedH>
void compositeTerms(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                    const Eigen::MatrixBase<DerivedV>& qd, Eigen::MatrixBase<DerivedB>& B,
                    Eigen::MatrixBase<DerivedH>& h) noexcept(ArmT::Traits::fixedSize) {
  CompositeScratch<ArmT> s(arm);
  compositeTerms<WithInertia, WithBias>(arm, s, q, qd, B, h);
}

}  // namespace detail
}  // namespace flexlink
