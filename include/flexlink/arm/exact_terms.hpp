/// \file
/// One link of the geometrically exact model (docs/models.md): an inextensible, unshearable
/// planar rod described by its rotation field psi(x) = phi'(x)^T delta in its base frame, whose
/// points sit at w(x) = integral_0^x e^{i psi(s)} ds. The integrals of the kinetic energy along
/// the link are not closed-form in delta: they are evaluated by the panel rule of
/// core/panel_rule.hpp, with the panel count chosen at setup (exactLinkTerms).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <type_traits>

#include "flexlink/arm/parameters.hpp"
#include "flexlink/beam/mode_set.hpp"
#include "flexlink/core/exception.hpp"
#include "flexlink/core/panel_rule.hpp"
#include "flexlink/core/planar.hpp"
#include "flexlink/core/setup_linkage.hpp"
#include "flexlink/core/sincos.hpp"

namespace flexlink {

/// Setup-time constants of one link of the geometrically exact model.
struct ExactLinkTerms {
  static constexpr int nodesPerPanel = PanelRule::nodes;
  int modes = 0;
  int offset = 0;  ///< index of delta_i1 in q
  int panels = 0;
  double length = 0.0, density = 0.0, panelLength = 0.0;
  /// phi_j'(x_k) at the K = 8 P nodes of the P panels, row k (panel by panel, ascending x)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> slope;
  Eigen::VectorXd tipSlope;  ///< phi_j'(l)
  /// the panel rule scaled to this link: h S (running integrals), h w (weights), rho h w
  Eigen::Matrix<double, nodesPerPanel, nodesPerPanel> running;
  Eigen::Matrix<double, nodesPerPanel, 1> weight, mass;
  /// max relative change of the link's integrals when the panels are doubled, at the setup's
  /// test states (slopes up to 1.5 rad): the quadrature's error estimate
  double quadratureChange = 0.0;
};

/// Storage of exactLinkSums and its results, all in the link's base frame (mu = rho dx):
///   c = integral(mu w), second = integral(mu |w|^2), W_l = integral(mu dw/d delta_l),
///   v_l = integral(mu Re(conj(i w) dw/d delta_l)), M_lk = integral(mu Re(conj(dw_l) dw_k));
///   with a rate: F = integral(mu b), torque = integral(mu Re(conj(i w) b)),
///   f_l = integral(mu Re(conj(dw/d delta_l) b)), b = local - omega^2 w + 2 i omega wdot + wddot
///   the acceleration at qdd = 0; the tip w(l), dw(l)/d delta, wdot(l), wddot(l).
/// \tparam Modes the link's mode count if fixed; MaxModes a bound for run-time counts (no
/// allocation when fixed).
template <class Scalar, int Modes = Eigen::Dynamic, int MaxModes = Eigen::Dynamic>
struct ExactLinkScratch {
  static constexpr int Nodes = PanelRule::nodes;
  static constexpr int Max = Modes != Eigen::Dynamic ? Modes : MaxModes;
  /// the integrands at a panel's nodes, as columns: e^{i psi} (x, y), i e^{i psi} phi_l'
  /// (x: m, y: m), -e^{i psi} psidot^2 (x, y); their running integrals are w, dw/d delta_l and
  /// wddot (wdot is dw/d delta times the rates)
  static constexpr int Columns = Modes != Eigen::Dynamic ? 4 + 2 * Modes : Eigen::Dynamic;
  static constexpr int MaxColumns = Max != Eigen::Dynamic ? 4 + 2 * Max : Eigen::Dynamic;
  using Vector = Eigen::Matrix<Scalar, Modes, 1, 0, Max, 1>;
  using Matrix = Eigen::Matrix<Scalar, Modes, Modes, 0, Max, Max>;
  using Panel = Eigen::Matrix<Scalar, Nodes, Columns, 0, Nodes, MaxColumns>;
  using Row = Eigen::Matrix<Scalar, 1, Columns, Eigen::RowMajor, 1, MaxColumns>;
  using NodeVector = Eigen::Matrix<Scalar, Nodes, 1>;
  using C = Planar<Scalar>;

  Panel integrand, running;  // at the nodes: the integrands and their integrals from 0
  Row start;                 // the integrals from 0 to the panel's start (the tip at the end)
  Vector Wx, Wy, v, f;
  Matrix M;
  C c, wTip, wTipRate, wTipAcceleration, F;
  Scalar second, torque;
  int modes = 0;

  ExactLinkScratch() = default;
  explicit ExactLinkScratch(int m) { resize(m); }
  void resize(int m) {
    modes = m;
    for (Vector* x : {&Wx, &Wy, &v, &f}) x->resize(m);
    M.resize(m, m);
    integrand.resize(Nodes, 4 + 2 * m);
    running.resize(Nodes, 4 + 2 * m);
    start.resize(4 + 2 * m);
  }
  /// dw(l)/d delta_l (after exactLinkSums)
  C tipDerivative(int l) const { return C(start(2 + l), start(2 + modes + l)); }
};

namespace detail {
/// e^{i psi}: the inline sinCos for doubles, the scalar's own sin and cos otherwise.
template <class S>
Planar<S> unitPhase(const S& psi) {
  return Planar<S>::polar(psi);
}
inline Planar<double> unitPhase(double psi) noexcept {
  double s, c;
  sinCos(psi, s, c);
  return Planar<double>(c, s);
}
/// cos psi and sin psi of a panel's nodes into x and y: while every |psi| <= pi/2 (the usual
/// case) one branch-free loop over plain arrays (measured: g++ 12 evaluates forward dynamics of
/// the paper's arm in 510 instead of 625 ns with it), else node by node.
template <class Psi, class X, class Y>
void unitPhases(const Psi& psi, X&& x, Y&& y) {
  using S = typename Psi::Scalar;
  if constexpr (std::is_same_v<S, double>) {
    constexpr int n = Psi::SizeAtCompileTime;
    static_assert(n != Eigen::Dynamic, "a panel's nodes");
    if (psi.cwiseAbs().maxCoeff() <= 1.5707963267948966) {
      alignas(64) double angle[n], sine[n], cosine[n];
      for (int j = 0; j < n; ++j) angle[j] = psi(j);
      for (int j = 0; j < n; ++j) sinCosNear(angle[j], sine[j], cosine[j]);
      for (int j = 0; j < n; ++j) {
        x(j) = cosine[j];
        y(j) = sine[j];
      }
      return;
    }
  }
  for (Eigen::Index j = 0; j < psi.size(); ++j) {
    const Planar<S> e = unitPhase(psi(j));
    x(j) = e.x;
    y(j) = e.y;
  }
}
}  // namespace detail

/// The integrals of ExactLinkScratch for the link `L` at deflections d (m entries), rates dd
/// (read with WithBias), the base frame's angular rate omega and the acceleration of the base
/// point r_i in the base frame `local` (at qdd = 0). Scalar: double or a differentiation scalar
/// (d only); allocates nothing. Per panel: the running integrals of the 4 + 2m integrands as one
/// 8 x 8 by 8 x (4 + 2m) product with the panel's integration matrix, the sums over its nodes
/// as products with the node masses.
template <bool WithInertia, bool WithBias, class Scalar, int Modes, int MaxModes, class DerivedD,
          class DerivedDD>
void exactLinkSums(const ExactLinkTerms& L, ExactLinkScratch<Scalar, Modes, MaxModes>& s,
                   const Eigen::MatrixBase<DerivedD>& d, const Eigen::MatrixBase<DerivedDD>& dd,
                   double omega, const Planar<Scalar>& local) noexcept {
  using Scratch = ExactLinkScratch<Scalar, Modes, MaxModes>;
  using C = Planar<Scalar>;
  using NodeVector = typename Scratch::NodeVector;
  constexpr int Nodes = PanelRule::nodes;
  constexpr int Max = Scratch::Max;
  // (row-major like ExactLinkTerms::slope; a single column is the same storage column-major)
  using Slopes = Eigen::Matrix<double, Nodes, Modes, Modes == 1 ? Eigen::ColMajor : Eigen::RowMajor,
                               Nodes, Max>;
  const int m = Modes != Eigen::Dynamic ? Modes : L.modes;
  const int columns = WithBias ? 4 + 2 * m : 2 + 2 * m;
  // (compile-time sizes where the mode count is fixed: Eigen's small fixed products)
  constexpr int Used =
      Modes != Eigen::Dynamic ? (WithBias ? 4 + 2 * Modes : 2 + 2 * Modes) : Eigen::Dynamic;
  const double omega2 = omega * omega;
  const Scalar zero(0.0);
  auto Q = s.integrand.template leftCols<Used>(columns);
  auto R = s.running.template leftCols<Used>(columns);
  auto start = s.start.template head<Used>(columns);
  // (views of the link's size: the storage is sized for the arm's largest link)
  auto Wx = s.Wx.template head<Modes>(m), Wy = s.Wy.template head<Modes>(m);
  auto v = s.v.template head<Modes>(m), f = s.f.template head<Modes>(m);
  auto M = s.M.template topLeftCorner<Modes, Modes>(m, m);
  s.modes = m;
  start.setConstant(zero);
  s.c = s.F = C(zero, zero);
  s.second = s.torque = zero;
  if constexpr (WithInertia) {
    Wx.setConstant(zero);
    Wy.setConstant(zero);
    v.setConstant(zero);
    M.setConstant(zero);
  }
  if constexpr (WithBias) f.setConstant(zero);
  const auto running = L.running.template cast<Scalar>();
  const auto weight = L.weight.template cast<Scalar>();
  for (int p = 0; p < L.panels; ++p) {
    const Eigen::Map<const Slopes> phi(L.slope.data() + static_cast<Eigen::Index>(p) * Nodes * m,
                                       Nodes, m);
    // (column by column: products with a cast of a run-time-sized operand would evaluate it
    // into a temporary, on the heap)
    NodeVector psi = NodeVector::Constant(zero);
    for (int l = 0; l < m; ++l) psi += phi.col(l).template cast<Scalar>() * d(l);
    detail::unitPhases(psi, Q.col(0), Q.col(1));
    for (int l = 0; l < m; ++l) {
      Q.col(2 + l) = -Q.col(1).cwiseProduct(phi.col(l).template cast<Scalar>());
      Q.col(2 + m + l) = Q.col(0).cwiseProduct(phi.col(l).template cast<Scalar>());
    }
    if constexpr (WithBias) {
      const Eigen::Matrix<double, Nodes, 1> rate = phi.lazyProduct(dd);
      const NodeVector r2 = rate.cwiseAbs2().template cast<Scalar>();
      Q.col(2 + 2 * m) = -r2.cwiseProduct(Q.col(0));
      Q.col(3 + 2 * m) = -r2.cwiseProduct(Q.col(1));
    }
    // R = start + (h S) Q as sums of columns of h S (whole packets; Eigen's blocked kernels
    // cost more than this work at these sizes)
    for (int c = 0; c < columns; ++c) {
      auto column = R.col(c);
      column.setConstant(start(c));
      for (int j = 0; j < Nodes; ++j) column += running.col(j) * Q(j, c);
    }
    const auto mass = L.mass.template cast<Scalar>();
    const auto wx = R.col(0), wy = R.col(1);
    const auto Ax = R.template middleCols<Modes>(2, m);
    const auto Ay = R.template middleCols<Modes>(2 + m, m);
    s.c += C(mass.dot(wx), mass.dot(wy));
    s.second += mass.dot(wx.cwiseAbs2() + wy.cwiseAbs2());
    if constexpr (WithInertia) {
      const NodeVector mx = mass.cwiseProduct(wx), my = mass.cwiseProduct(wy);
      for (int l = 0; l < m; ++l) {  // (column by column: whole packets over the nodes)
        const NodeVector ax = mass.cwiseProduct(Ax.col(l)), ay = mass.cwiseProduct(Ay.col(l));
        Wx(l) += ax.sum();
        Wy(l) += ay.sum();
        v(l) += Ay.col(l).dot(mx) - Ax.col(l).dot(my);
        for (int k = 0; k <= l; ++k) M(k, l) += ax.dot(Ax.col(k)) + ay.dot(Ay.col(k));
      }
    }
    if constexpr (WithBias) {
      NodeVector wdx = NodeVector::Constant(zero), wdy = wdx;  // wdot = (dw/d delta) ddelta
      for (int l = 0; l < m; ++l) {
        wdx += Ax.col(l) * dd(l);
        wdy += Ay.col(l) * dd(l);
      }
      const auto wddx = R.col(2 + 2 * m), wddy = R.col(3 + 2 * m);
      const NodeVector bx = (-omega2 * wx - (2.0 * omega) * wdy + wddx).array() + local.x;
      const NodeVector by = (-omega2 * wy + (2.0 * omega) * wdx + wddy).array() + local.y;
      const NodeVector mbx = mass.cwiseProduct(bx), mby = mass.cwiseProduct(by);
      s.F += C(mbx.sum(), mby.sum());
      s.torque += wx.dot(mby) - wy.dot(mbx);
      f.noalias() += Ax.transpose().lazyProduct(mbx) + Ay.transpose().lazyProduct(mby);
    }
    start.noalias() += weight.transpose().lazyProduct(Q);
  }
  if constexpr (WithInertia) {
    for (int l = 0; l < m; ++l) {
      for (int k = 0; k < l; ++k) M(l, k) = M(k, l);
    }
  }
  s.wTip = C(start(0), start(1));
  if constexpr (WithBias) {
    C rate(zero, zero);
    for (int l = 0; l < m; ++l) rate += dd(l) * s.tipDerivative(l);
    s.wTipRate = rate;
    s.wTipAcceleration = C(start(2 + 2 * m), start(3 + 2 * m));
  }
}

/// The constants of link `link` (nullptr set: a rigid link, one panel, exact) with the fewest
/// panels whose doubling changes the link's integrals by at most 1e-11 relative at two test
/// states with slopes up to 1.5 rad and rates (ExactLinkTerms::quadratureChange), then
/// multiplied by `refinement`. Throws NumericalFailure if 256 panels do not reach that.
FLEXLINK_SETUP_INLINE ExactLinkTerms exactLinkTerms(const LinkParameters& link, int offset,
                                                    const DynamicModeSet* set, int refinement = 1)
#if FLEXLINK_SETUP_DEFINITIONS
{
  const int m = set ? set->count() : 0;
  const auto build = [&](int panels) {
    ExactLinkTerms t;
    t.modes = m;
    t.offset = offset;
    t.length = link.length;
    t.density = link.density;
    t.panels = panels;
    t.panelLength = link.length / panels;
    const PanelRule& rule = PanelRule::rule();
    for (int k = 0; k < PanelRule::nodes; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      t.weight(k) = t.panelLength * rule.weight[kk];
      t.mass(k) = link.density * t.weight(k);
      for (int j = 0; j < PanelRule::nodes; ++j) {
        t.running(k, j) = t.panelLength * rule.running[kk][static_cast<std::size_t>(j)];
      }
    }
    t.slope.resize(static_cast<Eigen::Index>(panels) * PanelRule::nodes, m);
    t.tipSlope = set ? Eigen::VectorXd(set->tipSlope()) : Eigen::VectorXd::Zero(0);
    for (int p = 0; p < panels; ++p) {
      for (int j = 0; j < PanelRule::nodes; ++j) {
        const double x = (p + PanelRule::rule().node[static_cast<std::size_t>(j)]) * t.panelLength;
        for (int l = 0; l < m; ++l) {
          t.slope(p * PanelRule::nodes + j, l) = set->shape(l).derivative(1, x);
        }
      }
    }
    return t;
  };
  if (m == 0) return build(refinement);
  // test states: two deflection patterns scaled to a largest slope of 1.5 rad, with rates
  const auto flatten = [&](const ExactLinkTerms& t, const Eigen::VectorXd& d,
                           const Eigen::VectorXd& dd) {
    ExactLinkScratch<double> s(m);
    exactLinkSums<true, true>(t, s, d, dd, 1.3, Planar<double>(0.4, -0.7));
    Eigen::VectorXd out(12 + 6 * m + m * m);
    int k = 0;
    for (const Planar<double>& z : {s.c, s.wTip, s.wTipRate, s.wTipAcceleration, s.F}) {
      out(k++) = z.x;
      out(k++) = z.y;
    }
    out(k++) = s.second;
    out(k++) = s.torque;
    for (int l = 0; l < m; ++l) {
      for (double x :
           {s.Wx(l), s.Wy(l), s.v(l), s.f(l), s.tipDerivative(l).x, s.tipDerivative(l).y}) {
        out(k++) = x;
      }
      for (int r = 0; r < m; ++r) out(k++) = s.M(l, r);
    }
    return out;
  };
  const ExactLinkTerms fine = build(64);  // (only for the test states' scale)
  std::array<Eigen::VectorXd, 2> deflection;
  for (int pattern = 0; pattern < 2; ++pattern) {
    Eigen::VectorXd d(m);
    for (int l = 0; l < m; ++l) d(l) = (pattern == 0 ? 1.0 : (l % 2 ? -1.0 : 1.0)) / (1.0 + l);
    const double largest = (fine.slope * d).cwiseAbs().maxCoeff();
    deflection[static_cast<std::size_t>(pattern)] = d * (1.5 / largest);
  }
  const Eigen::VectorXd rate = Eigen::VectorXd::LinSpaced(m, 1.0, -0.5);
  const double sMax = set->beta()(m - 1) * link.length;
  int panels = std::max(1, static_cast<int>(std::ceil(sMax / 8.0)));
  for (; panels <= 256; ++panels) {
    const ExactLinkTerms t = build(panels), doubled = build(2 * panels);
    double change = 0.0;
    for (const Eigen::VectorXd& d : deflection) {
      const Eigen::VectorXd a = flatten(t, d, rate), b = flatten(doubled, d, rate);
      change = std::max(change, (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff());
    }
    if (change <= 1e-11) {
      ExactLinkTerms chosen = refinement == 1 ? t : build(refinement * panels);
      chosen.quadratureChange = change;
      return chosen;
    }
  }
  throw NumericalFailure("links: the geometrically exact model's quadrature of a link with " +
                         std::to_string(m) + " modes did not converge in 256 panels");
}
#else
    ;
#endif

}  // namespace flexlink
