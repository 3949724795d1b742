/// \file
/// Setup-time expansion of the inertia matrix B(q) of eqs. (8)-(11) into a table of constant
/// coefficients, the general-n form of the paper's eq. (32):
///   B_ab(q) = sum_t (c_t cos(phi_t) + s_t sin(phi_t)) * (1 or delta_k),
/// where phi_t = theta_{u+1} + ... + theta_v is a relative angle of links u < v.
///
/// The expansion uses the kinematics (1)-(7) written with complex numbers (every 2x2 matrix
/// of the planar model, A_i, E_i = 1 + i y'_ie and S = i, commutes with the others):
///   W_k = e^{i Theta_k} prod_{l<k} (1 + i y'_l),  r_{k+1} = r_k + W_k (l_k + i y_k(l_k)),
///   p(x) = r_i + W_i (x + i y_i(x)) on link i.
/// Jacobian columns of p are built symbolically and integrated against the link's moments
/// (eq. 24), and every product is truncated to first order in the deflections, which is the
/// model of the paper (docs/errata.md, "What the model is").
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <tuple>
#include <vector>

#include "flexlink/core/setup_linkage.hpp"

namespace flexlink {

/// One constant coefficient of B: entry (row <= col), relative angle of links (u, v) with
/// u < v (u == v: no angle dependence), and linear factor delta_k (k < 0: none).
struct InertiaTerm {
  int row = 0;
  int col = 0;
  int u = 0;
  int v = 0;
  int delta = -1;
  double cosCoeff = 0.0;
  double sinCoeff = 0.0;
};

/// Per-link data the expansion needs (all at setup; indices are 0-based).
struct LinkInertiaData {
  double length = 0.0;
  double mass = 0.0;          ///< m_i
  double firstMoment = 0.0;   ///< m_i d_i
  double secondMoment = 0.0;  ///< J_oi
  double tipPointMass = 0.0;  ///< hub i+1 mass, or payload mass for the last link
  double hubInertia = 0.0;    ///< J_hi, rotating with link i's frame
  Eigen::VectorXd tipValue;   ///< phi_ij(l_i)
  Eigen::VectorXd tipSlope;   ///< phi'_ij(l_i)
  Eigen::VectorXd v, w;       ///< eq. (24d-e)
  Eigen::MatrixXd z;          ///< eq. (24f)
  int offset = 0;             ///< index of delta_i1 in q
};

namespace detail {

/// c * e^{i Theta_angle} * (delta < 0 ? 1 : delta_k), Theta_0 = 0.
struct SymbolicTerm {
  int angle;
  int delta;
  std::complex<double> c;
};

/// A complex quantity, linear in the deflections, as a sum of SymbolicTerm.
class SymbolicComplex {
 public:
  SymbolicComplex() = default;
  static SymbolicComplex constant(std::complex<double> c, int angle = 0) {
    SymbolicComplex s;
    s.add({angle, -1, c});
    return s;
  }
  void add(const SymbolicTerm& t) {
    if (t.c == 0.0) return;
    for (auto& e : terms_) {
      if (e.angle == t.angle && e.delta == t.delta) {
        e.c += t.c;
        return;
      }
    }
    terms_.push_back(t);
  }
  SymbolicComplex& operator+=(const SymbolicComplex& o) {
    for (const auto& t : o.terms_) add(t);
    return *this;
  }
  friend SymbolicComplex operator+(SymbolicComplex a, const SymbolicComplex& b) { return a += b; }
  friend SymbolicComplex operator-(SymbolicComplex a, const SymbolicComplex& b) {
    return a += b * std::complex<double>(-1.0);
  }
  friend SymbolicComplex operator*(const SymbolicComplex& a, std::complex<double> k) {
    SymbolicComplex r;
    for (auto t : a.terms_) {
      t.c *= k;
      r.add(t);
    }
    return r;
  }
  /// Product truncated to first order in the deflections. At most one factor of each term
  /// pair may carry an angle (true for every product of the planar kinematics).
  friend SymbolicComplex operator*(const SymbolicComplex& a, const SymbolicComplex& b) {
    SymbolicComplex r;
    for (const auto& x : a.terms_) {
      for (const auto& y : b.terms_) {
        if (x.delta >= 0 && y.delta >= 0) continue;
        r.add({x.angle + y.angle, std::max(x.delta, y.delta), x.c * y.c});
      }
    }
    return r;
  }
  const std::vector<SymbolicTerm>& terms() const { return terms_; }
  bool empty() const { return terms_.empty(); }

 private:
  std::vector<SymbolicTerm> terms_;
};

/// Accumulates real first-order terms Re[a conj(b)] * moment into entry (row, col).
class InertiaAccumulator {
 public:
  void addProduct(int row, int col, const SymbolicComplex& a, const SymbolicComplex& b,
                  double moment) {
    if (moment == 0.0) return;
    for (const auto& x : a.terms()) {
      for (const auto& y : b.terms()) {
        if (x.delta >= 0 && y.delta >= 0) continue;
        const std::complex<double> c = x.c * std::conj(y.c) * moment;
        const int delta = std::max(x.delta, y.delta);
        // Re[c e^{i(Theta_x - Theta_y)}]
        if (x.angle == y.angle) {
          addTerm(row, col, x.angle, x.angle, delta, c.real(), 0.0);
        } else if (x.angle > y.angle) {
          addTerm(row, col, y.angle, x.angle, delta, c.real(), -c.imag());
        } else {
          addTerm(row, col, x.angle, y.angle, delta, c.real(), c.imag());
        }
      }
    }
  }
  void addConstant(int row, int col, double value) { addTerm(row, col, 0, 0, -1, value, 0.0); }

  /// Terms of the upper triangle, merged, with (near) cancellations removed.
  std::vector<InertiaTerm> terms(double relativeCutoff = 1e-15) const {
    double largest = 0.0;
    for (const auto& kv : table_) {
      largest = std::max({largest, std::abs(kv.second.first), std::abs(kv.second.second)});
    }
    std::vector<InertiaTerm> out;
    for (const auto& kv : table_) {
      const auto& key = kv.first;
      InertiaTerm t;
      std::tie(t.row, t.col, t.u, t.v, t.delta) = key;
      t.cosCoeff = kv.second.first;
      t.sinCoeff = kv.second.second;
      if (std::abs(t.cosCoeff) <= relativeCutoff * largest) t.cosCoeff = 0.0;
      if (std::abs(t.sinCoeff) <= relativeCutoff * largest) t.sinCoeff = 0.0;
      if (t.u == t.v) {
        t.u = t.v = 0;
        t.sinCoeff = 0.0;
      }
      if (t.cosCoeff != 0.0 || t.sinCoeff != 0.0) out.push_back(t);
    }
    return out;
  }

 private:
  void addTerm(int row, int col, int u, int v, int delta, double c, double s) {
    if (row > col) std::swap(row, col);  // B is symmetric; the products are summed both ways
    if (u == v) u = v = 0;
    auto& e = table_[std::make_tuple(row, col, u, v, delta)];
    e.first += c;
    e.second += s;
  }
  std::map<std::tuple<int, int, int, int, int>, std::pair<double, double>> table_;
};

}  // namespace detail

namespace detail {

/// Frames W_k, joint positions r_k (k = 1..n+1) and tip slopes y'_ke of the chain (eqs. 1-7)
/// as symbolic first-order quantities.
struct SymbolicChain {
  std::vector<SymbolicComplex> W, r, tipSlope, tipOffset;

  explicit SymbolicChain(const std::vector<LinkInertiaData>& links) {
    using C = std::complex<double>;
    const C I(0.0, 1.0);
    const int n = static_cast<int>(links.size());
    W.resize(static_cast<std::size_t>(n + 1));
    r.resize(static_cast<std::size_t>(n + 2));
    tipSlope.resize(static_cast<std::size_t>(n));
    tipOffset.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const auto& L = links[static_cast<std::size_t>(k)];
      SymbolicComplex slope, offset = SymbolicComplex::constant(L.length);
      for (int j = 0; j < L.tipValue.size(); ++j) {
        slope.add({0, L.offset + j, C(L.tipSlope(j))});
        offset.add({0, L.offset + j, I * L.tipValue(j)});
      }
      tipSlope[static_cast<std::size_t>(k)] = slope;    // y'_ke
      tipOffset[static_cast<std::size_t>(k)] = offset;  // l_k + i y_ke
    }
    for (int k = 1; k <= n; ++k) {
      SymbolicComplex rotation = SymbolicComplex::constant(1.0);
      for (int l = 0; l < k - 1; ++l) rotation += tipSlope[static_cast<std::size_t>(l)] * I;
      W[static_cast<std::size_t>(k)] = SymbolicComplex::constant(1.0, k) * rotation;
    }
    for (int k = 1; k <= n; ++k) {
      r[static_cast<std::size_t>(k + 1)] =
          r[static_cast<std::size_t>(k)] +
          W[static_cast<std::size_t>(k)] * tipOffset[static_cast<std::size_t>(k - 1)];
    }
  }
};

}  // namespace detail

/// Expands B(q) for links `links` (0-based, hub inertias and tip point masses included) and
/// a payload of rotational inertia `payloadInertia`. `coordinates` is N = n + sum m_i.
FLEXLINK_SETUP_INLINE std::vector<InertiaTerm> expandInertia(
    const std::vector<LinkInertiaData>& links, double payloadInertia, int coordinates)
#if FLEXLINK_SETUP_DEFINITIONS
{
  using detail::SymbolicComplex;
  using C = std::complex<double>;
  const C I(0.0, 1.0);
  const int n = static_cast<int>(links.size());
  const detail::SymbolicChain chain(links);
  const auto& W = chain.W;
  const auto& r = chain.r;
  const auto& tipSlope = chain.tipSlope;

  detail::InertiaAccumulator acc;
  // Translational kinetic energy of each link's body (link i: 1-based) with its tip point mass.
  for (int i = 1; i <= n; ++i) {
    const auto& L = links[static_cast<std::size_t>(i - 1)];
    const int mi = static_cast<int>(L.tipValue.size());
    const double tipMass = L.tipPointMass;
    const double M0 = L.mass + tipMass;
    const double M1 = L.firstMoment + tipMass * L.length;
    const double M2 = L.secondMoment + tipMass * L.length * L.length;
    const Eigen::VectorXd V = L.v + tipMass * L.tipValue;
    const Eigen::VectorXd Wm = L.w + tipMass * L.length * L.tipValue;
    const Eigen::MatrixXd Z = L.z + tipMass * L.tipValue * L.tipValue.transpose();
    const SymbolicComplex& Wi = W[static_cast<std::size_t>(i)];
    // Local deflection factor i * delta_ij for the mode-j part of rho(x) = x + i y_i(x).
    std::vector<SymbolicComplex> ownDelta(static_cast<std::size_t>(mi));
    for (int j = 0; j < mi; ++j) ownDelta[static_cast<std::size_t>(j)].add({0, L.offset + j, I});

    // Jacobian column of p(x): A + B x + sum_j C_j phi_ij(x).
    struct Column {
      int index;
      SymbolicComplex A, B;
      std::vector<SymbolicComplex> C;
    };
    std::vector<Column> columns;
    for (int k = 1; k <= i; ++k) {  // theta_k: i (p - r_k)
      Column col{
          k - 1, (r[static_cast<std::size_t>(i)] - r[static_cast<std::size_t>(k)]) * I, Wi * I, {}};
      for (int j = 0; j < mi; ++j) col.C.push_back(Wi * ownDelta[static_cast<std::size_t>(j)] * I);
      columns.push_back(col);
    }
    for (int k = 1; k < i; ++k) {  // delta_kj upstream: i W_k phi_e + (i phi'_e / E_k)(p - r_{k+1})
      const auto& Lk = links[static_cast<std::size_t>(k - 1)];
      for (int j = 0; j < Lk.tipValue.size(); ++j) {
        const SymbolicComplex G =
            (SymbolicComplex::constant(1.0) - tipSlope[static_cast<std::size_t>(k - 1)] * I) *
            (I * Lk.tipSlope(j));
        Column col{Lk.offset + j,
                   W[static_cast<std::size_t>(k)] * (I * Lk.tipValue(j)) +
                       G * (r[static_cast<std::size_t>(i)] - r[static_cast<std::size_t>(k + 1)]),
                   G * Wi,
                   {}};
        for (int l = 0; l < mi; ++l)
          col.C.push_back(G * Wi * ownDelta[static_cast<std::size_t>(l)]);
        columns.push_back(col);
      }
    }
    for (int j = 0; j < mi; ++j) {  // own deflection: i W_i phi_ij(x)
      Column col{L.offset + j, {}, {}, std::vector<SymbolicComplex>(static_cast<std::size_t>(mi))};
      col.C[static_cast<std::size_t>(j)] = Wi * I;
      columns.push_back(col);
    }
    for (const auto& a : columns) {
      for (const auto& b : columns) {
        if (a.index > b.index) continue;
        // B_ab = integral Re[J_a conj(J_b)] dm over the body, once per unordered pair.
        auto both = [&](const SymbolicComplex& x, const SymbolicComplex& y, double moment) {
          acc.addProduct(a.index, b.index, x, y, moment);
        };
        both(a.A, b.A, M0);
        both(a.A, b.B, M1);
        both(a.B, b.A, M1);
        both(a.B, b.B, M2);
        for (int j = 0; j < mi; ++j) {
          const auto uj = static_cast<std::size_t>(j);
          both(a.A, b.C[uj], V(j));
          both(a.C[uj], b.A, V(j));
          both(a.B, b.C[uj], Wm(j));
          both(a.C[uj], b.B, Wm(j));
          for (int l = 0; l < mi; ++l) both(a.C[uj], b.C[static_cast<std::size_t>(l)], Z(j, l));
        }
      }
    }
  }
  // Rotational kinetic energy: J_hi alpha_i^2 (eq. 9) and J_p (alpha_n + y'_ne)^2 (eq. 11).
  auto addRotation = [&](double inertia, int lastTheta, int lastSlopeLink) {
    if (inertia == 0.0) return;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(coordinates);
    for (int k = 0; k < lastTheta; ++k) a(k) = 1.0;
    for (int k = 0; k < lastSlopeLink; ++k) {
      const auto& Lk = links[static_cast<std::size_t>(k)];
      for (int j = 0; j < Lk.tipSlope.size(); ++j) a(Lk.offset + j) = Lk.tipSlope(j);
    }
    for (int p = 0; p < coordinates; ++p) {
      for (int q = p; q < coordinates; ++q) {
        if (a(p) != 0.0 && a(q) != 0.0) acc.addConstant(p, q, inertia * a(p) * a(q));
      }
    }
  };
  for (int i = 1; i <= n; ++i)
    addRotation(links[static_cast<std::size_t>(i - 1)].hubInertia, i, i - 1);
  addRotation(payloadInertia, n, n);
  return acc.terms();
}
#else
    ;
#endif

/// First moment of the whole arm, P(q) = integral of p dm over links, hubs and payload, to
/// first order in the deflections: P = sum_k e^{i Theta_k} (c_k0 + sum_d c_kd delta_d).
/// Returned as an n x (1 + N - n) complex matrix, row k-1 = Theta_k, column 0 = constant and
/// column 1 + d - n = delta_d. The gravitational potential is U = -Re[conj(g) P] (g complex).
/// The hub of link 1 sits at the fixed origin and contributes nothing.
FLEXLINK_SETUP_INLINE Eigen::MatrixXcd expandFirstMoment(const std::vector<LinkInertiaData>& links,
                                                         int coordinates)
#if FLEXLINK_SETUP_DEFINITIONS
{
  using detail::SymbolicComplex;
  const std::complex<double> I(0.0, 1.0);
  const int n = static_cast<int>(links.size());
  const detail::SymbolicChain chain(links);
  SymbolicComplex P;
  for (int i = 1; i <= n; ++i) {  // link body with its tip point mass: M0 r_i + W_i (M1 + i V d)
    const auto& L = links[static_cast<std::size_t>(i - 1)];
    const double tipMass = L.tipPointMass;
    SymbolicComplex local = SymbolicComplex::constant(L.firstMoment + tipMass * L.length);
    for (int j = 0; j < L.tipValue.size(); ++j) {
      local.add({0, L.offset + j, I * (L.v(j) + tipMass * L.tipValue(j))});
    }
    P += chain.r[static_cast<std::size_t>(i)] * std::complex<double>(L.mass + tipMass);
    P += chain.W[static_cast<std::size_t>(i)] * local;
  }
  Eigen::MatrixXcd table = Eigen::MatrixXcd::Zero(n, 1 + coordinates - n);
  for (const auto& t : P.terms()) {
    table(t.angle - 1, t.delta < 0 ? 0 : 1 + t.delta - n) += t.c;
  }
  return table;
}
#else
    ;
#endif

}  // namespace flexlink
