/// \file
/// Linearity of eq. (25) in constant parameters (the paper's closing remark, Sec. VIII):
///   B(q) qdd + h(q, qd) + K q + D qd + g(q) = Y(q, qd, qdd) pi.
/// pi collects, in this order,
///   - the coefficients of B over the basis beta_{i,j} = trig_i d_j (inertia_table.hpp, the
///     general form of the paper's b and t coefficients of eq. 32), one per table term;
///   - the modal stiffnesses K_k = omega_k^2 m_i, one per deflection coordinate;
///   - the diagonal damping D_kk, one per coordinate (joints first);
///   - with gravity, the real and imaginary parts of the first-moment coefficients c_kd
///     (inertia_terms.hpp), which enter through U = -Re[conj(g) e^{i Theta_k} c_kd d].
/// Each inertia parameter is the coefficient of a distinct kinetic-energy function
/// f(q) qd_a qd_b, and the Euler-Lagrange operator is injective on such quadratic forms, so
/// the columns of Y are linearly independent: every entry of pi is identifiable.
/// The layout is fixed by the arm's table at setup (terms that vanish for that arm are absent).
/// First-order model only: the nonlinear model's B is a quartic in the deflections whose
/// coefficients (nonlinear_terms.hpp) are not independent parameters of this table; it is
/// linear in the link, hub and payload masses and inertias, but that smaller regressor is not
/// built here, and regressorLayout throws for a nonlinear arm.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "flexlink/arm/dynamics.hpp"

namespace flexlink {

/// What one entry of pi is.
struct RegressorParameter {
  /// Joint: an elastic joint's parameter (elastic_joint_regressor.hpp), `row` the joint,
  /// `basis` which one (JointParameter)
  enum class Kind { Inertia, Stiffness, Damping, FirstMoment, Joint };
  Kind kind = Kind::Inertia;
  int row = 0;             ///< inertia: B entry (row <= col); stiffness/damping: coordinate
  int col = 0;             ///< inertia: B entry column; first moment: frame Theta_{row+1}
  int basis = -1;          ///< inertia: basis index j * trigSize + i; first moment: slot (0: 1)
  bool imaginary = false;  ///< first moment: Im c_kd (else Re)
  std::string description;
};

/// Regressor matrix type: N fixed rows (for fixed-size arms), parameters at run time.
template <class ArmT>
using RegressorMatrix = Eigen::Matrix<double, ArmT::Traits::coordinates, Eigen::Dynamic>;

namespace detail {

/// Whether first-moment coefficient c_kd is a parameter (with gravity, where it is nonzero);
/// the one rule regressorLayout and regressor share.
template <class ArmT>
bool firstMomentParameter(const ArmT& arm, int k, int d) noexcept {
  return arm.hasGravity() && arm.firstMomentTable()(k, d) != 0.0;
}

template <class ArmT>
std::string basisName(const ArmT& arm, int index) {
  const InertiaTable& table = arm.inertiaTable();
  const int i = index % table.trigSize, j = index / table.trigSize;
  std::string name;
  if (i > 0) {
    const int p = (i - 1) / 2;
    std::string angle;
    for (int k = table.pairU[static_cast<std::size_t>(p)];
         k < table.pairV[static_cast<std::size_t>(p)]; ++k) {
      angle += (angle.empty() ? "theta" : "+theta") + std::to_string(k + 1);
    }
    name = (i % 2 == 1 ? "cos(" : "sin(") + angle + ")";
  }
  if (j > 0) name += (name.empty() ? "" : " ") + coordinateName(arm, arm.links() + j - 1);
  return name.empty() ? "1" : name;
}

}  // namespace detail

/// The parameter layout of an arm (size and meaning of pi); setup path.
template <class ArmT>
std::vector<RegressorParameter> regressorLayout(const ArmT& arm) {
  using Kind = RegressorParameter::Kind;
  if (arm.usesRecursion()) {
    throw InvalidParameter(std::string("regressor: model is ") + modelName(arm.model()) +
                           "; the regressor is that of the first-order model (its table's "
                           "coefficients are the parameters)");
  }
  std::vector<RegressorParameter> layout;
  const InertiaTable& table = arm.inertiaTable();
  for (int e = 0; e < table.entries(); ++e) {
    for (int t = table.entryStart[static_cast<std::size_t>(e)];
         t < table.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
      RegressorParameter p;
      p.row = table.entryRow[static_cast<std::size_t>(e)];
      p.col = table.entryCol[static_cast<std::size_t>(e)];
      p.basis = table.basisIndex[static_cast<std::size_t>(t)];
      p.description = "B(" + coordinateName(arm, p.row) + "," + coordinateName(arm, p.col) +
                      ") x " + detail::basisName(arm, p.basis);
      layout.push_back(p);
    }
  }
  const int n = arm.links(), N = arm.coordinates();
  for (int k = n; k < N; ++k) {
    RegressorParameter p;
    p.kind = Kind::Stiffness;
    p.row = p.col = k;
    p.description = "K(" + coordinateName(arm, k) + ")";
    layout.push_back(p);
  }
  for (int k = 0; k < N; ++k) {
    RegressorParameter p;
    p.kind = Kind::Damping;
    p.row = p.col = k;
    p.description = "D(" + coordinateName(arm, k) + ")";
    layout.push_back(p);
  }
  if (arm.hasGravity()) {
    for (int k = 0; k < n; ++k) {
      for (int d = 0; d < arm.firstMomentTable().cols(); ++d) {
        if (!detail::firstMomentParameter(arm, k, d)) continue;
        for (bool imaginary : {false, true}) {
          RegressorParameter p;
          p.kind = Kind::FirstMoment;
          p.col = k;
          p.basis = d;
          p.imaginary = imaginary;
          p.description = std::string(imaginary ? "Im" : "Re") + " c(Theta" +
                          std::to_string(k + 1) + ", " +
                          (d == 0 ? std::string("1") : coordinateName(arm, n + d - 1)) + ")";
          layout.push_back(p);
        }
      }
    }
  }
  return layout;
}

/// pi of the arm, in the order of regressorLayout.
template <class ArmT>
Eigen::VectorXd regressorParameters(const ArmT& arm) {
  const std::vector<RegressorParameter> layout = regressorLayout(arm);
  Eigen::VectorXd pi(static_cast<Eigen::Index>(layout.size()));
  const auto& coefficient = arm.inertiaTable().coefficient;
  for (std::size_t p = 0; p < layout.size(); ++p) {
    const RegressorParameter& par = layout[p];
    switch (par.kind) {
      case RegressorParameter::Kind::Inertia:
        pi(static_cast<Eigen::Index>(p)) = coefficient[p];  // the table's own order
        break;
      case RegressorParameter::Kind::Stiffness:
        pi(static_cast<Eigen::Index>(p)) = arm.stiffness()(par.row);
        break;
      case RegressorParameter::Kind::Damping:
        pi(static_cast<Eigen::Index>(p)) = arm.damping()(par.row, par.row);
        break;
      case RegressorParameter::Kind::FirstMoment: {
        const std::complex<double> c = arm.firstMomentTable()(par.col, par.basis);
        pi(static_cast<Eigen::Index>(p)) = par.imaginary ? c.imag() : c.real();
        break;
      }
      case RegressorParameter::Kind::Joint:  // (not in a link model's layout)
        break;
    }
  }
  return pi;
}

/// Y(q, qd, qdd) into `Y` (N x regressorLayout(arm).size(), sized by the caller); noexcept
/// and allocation-free for fixed-size arms. Column by column it is the Euler-Lagrange image
/// of its parameter's term: for B coefficient c f(q) on entry (a, b),
///   Y_a += f qdd_b + fdot qd_b (and symmetrically for b != a),
///   Y -= w qd_a qd_b grad f,  w = 1/2 (a == b) or 1.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA, class DerivedY>
void regressor(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
               const Eigen::MatrixBase<DerivedV>& qd, const Eigen::MatrixBase<DerivedA>& qdd,
               Eigen::MatrixBase<DerivedY>& Y) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates() &&
               qdd.size() == arm.coordinates() && Y.rows() == arm.coordinates());
  const InertiaTable& table = arm.inertiaTable();
  const int n = arm.links(), N = arm.coordinates(), T = table.trigSize;
  const detail::InertiaBasis<ArmT> basis(arm, q);
  detail::VelocityScratch<ArmT> scratch(arm);
  detail::basisRate(arm, basis, q, qd, scratch);
  const auto& rates = scratch.rates;
  Y.setZero();
  int column = 0;
  for (int e = 0; e < table.entries(); ++e) {
    const int a = table.entryRow[static_cast<std::size_t>(e)],
              b = table.entryCol[static_cast<std::size_t>(e)];
    const double w = (a == b ? 0.5 : 1.0) * qd(a) * qd(b);
    for (int t = table.entryStart[static_cast<std::size_t>(e)];
         t < table.entryStart[static_cast<std::size_t>(e) + 1]; ++t, ++column) {
      const int index = table.basisIndex[static_cast<std::size_t>(t)];
      const double value = basis.values(index), rate = rates(index);
      Y(a, column) += value * qdd(b) + rate * qd(b);
      if (a != b) Y(b, column) += value * qdd(a) + rate * qd(a);
      const int i = index % T, j = index / T;
      if (i > 0) {  // d f / d theta_k = trig_i' d_j for the angles of pair p
        const int p = (i - 1) / 2;
        const double slope = basis.trigSlope(i) * (j > 0 ? q(n + j - 1) : 1.0);
        for (int k = table.pairU[static_cast<std::size_t>(p)];
             k < table.pairV[static_cast<std::size_t>(p)]; ++k) {
          Y(k, column) -= w * slope;
        }
      }
      if (j > 0) Y(n + j - 1, column) -= w * basis.trig(i);
    }
  }
  for (int k = n; k < N; ++k) Y(k, column++) = q(k);
  for (int k = 0; k < N; ++k) Y(k, column++) = qd(k);
  if (!arm.hasGravity()) return;
  // U = -Re[conj(g) e^{i Theta_k} c d]: dU/dtheta_j (j <= k) = -Re[conj(g) i e c] d,
  // dU/d delta = -Re[conj(g) e c], for c = 1 (Re part) and c = i (Im part).
  const std::complex<double> I(0.0, 1.0), conjG = std::conj(arm.gravity());
  const auto& moment = arm.firstMomentTable();
  std::complex<double> frame(1.0, 0.0);
  for (int k = 0; k < n; ++k) {
    frame *= std::polar(1.0, static_cast<double>(q(k)));
    for (int d = 0; d < moment.cols(); ++d) {
      if (!detail::firstMomentParameter(arm, k, d)) continue;
      const double factor = d == 0 ? 1.0 : q(n + d - 1);
      for (const std::complex<double> unit : {std::complex<double>(1.0), I}) {
        const double angular = -std::real(conjG * I * frame * unit) * factor;
        for (int j = 0; j <= k; ++j) Y(j, column) = angular;
        if (d > 0) Y(n + d - 1, column) = -std::real(conjG * frame * unit);
        ++column;
      }
    }
  }
}

}  // namespace flexlink
