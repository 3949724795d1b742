/// \file
/// ModeSet<M>: the first M clamped-mass mode shapes of one link, normalised, with the modal
/// integrals of eq. (24). Everything here is computed once, at setup.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "flexlink/beam/boundary.hpp"
#include "flexlink/beam/frequency_equation.hpp"
#include "flexlink/beam/mode_shape.hpp"
#include "flexlink/core/exception.hpp"
#include "flexlink/core/gauss_legendre.hpp"

namespace flexlink {

/// Composite Gauss-Legendre rule on [0, l] (the 20-point rule on each panel).
struct LinkQuadrature {
  std::vector<double> nodes;
  std::vector<double> weights;

  LinkQuadrature(double length, int panels) {
    const auto& abscissa = GaussLegendre20::rule().abscissa;  // (the non-negative half)
    const auto& weight = GaussLegendre20::rule().weight;
    const double h = length / panels;
    for (int p = 0; p < panels; ++p) {
      const double centre = (p + 0.5) * h;
      for (std::size_t i = 0; i < abscissa.size(); ++i) {
        const double offset = 0.5 * h * abscissa[i];
        const double wgt = 0.5 * h * weight[i];
        nodes.push_back(centre + offset);
        weights.push_back(wgt);
        nodes.push_back(centre - offset);
        weights.push_back(wgt);
      }
    }
  }
};

/// The first `count()` modes of a uniform clamped link with tip body `tip` (Sec. IV).
///
/// Conventions (docs/errata.md, "Mode shapes"): phi''(0) > 0, and the boundary-weighted
/// normalisation
///   integral(rho phi_j phi_k) + [phi_j, phi_j'](l) [[M_L, MD], [MD, J_L]] [phi_k, phi_k'](l)^T
///   = m delta_jk   (eq. 30 with the tip terms),
/// so that k_jk = integral(EI phi_j'' phi_k'') = omega_j^2 m delta_jk (eq. 35).
///
/// \tparam M number of modes, or Eigen::Dynamic (then pass the count to the constructor).
template <int M>
class ModeSet {
 public:
  using Vector = Eigen::Matrix<double, M, 1>;
  using Matrix = Eigen::Matrix<double, M, M>;

  /// Solves the frequency equation and normalises the shapes. Throws InvalidParameter for a
  /// bad beam, tip body or mode count.
  ModeSet(const BeamProperties& beam, const TipBody& tip, int count = (M == Eigen::Dynamic ? 0 : M),
          const RootSearchOptions& options = {})
      : beam_(beam), tip_(tip) {
    beam.validate("link");
    tip.validate("tip");
    if (count < 1 || (M != Eigen::Dynamic && count != M)) {
      throw InvalidParameter(
          "mode count must be >= 1" +
          std::string(M != Eigen::Dynamic ? " and equal to the template size " + std::to_string(M)
                                          : std::string()) +
          ", got " + std::to_string(count));
    }
    const DimensionlessTip dimless = DimensionlessTip::from(beam, tip);
    const std::vector<double> roots = frequencyRoots(count, dimless, options);
    resize(count);
    const double l = beam.length;
    const double m = beam.mass();
    for (int j = 0; j < count; ++j) {
      const double s = roots[static_cast<std::size_t>(j)];
      const Eigen::Matrix2d f = frequencyMatrix(s, dimless);
      // Null vector of F from its better-conditioned row.
      const int row = f.row(0).norm() >= f.row(1).norm() ? 0 : 1;
      ModeShape shape{s, l, f(row, 1), -f(row, 0)};
      const double n = std::hypot(shape.a, shape.r);
      shape.a /= n;
      shape.r /= n;
      shapes_.push_back(shape);
      beta_(j) = s / l;
      omega_(j) = beta_(j) * beta_(j) * std::sqrt(beam.rigidity / beam.density);
    }
    const double sMax = roots.back();
    const LinkQuadrature rule(l, std::max(8, static_cast<int>(std::ceil(sMax)) + 4));
    // Normalise each shape in the boundary-weighted norm, then fix the sign phi''(0) > 0.
    for (int j = 0; j < count; ++j) {
      ModeShape& shape = shapes_[static_cast<std::size_t>(j)];
      double norm2 = 0.0;
      for (std::size_t q = 0; q < rule.nodes.size(); ++q) {
        const double v = shape.value(rule.nodes[q]);
        norm2 += rule.weights[q] * beam.density * v * v;
      }
      const auto tipValues = shape.all(l);
      norm2 += tip.mass * tipValues[0] * tipValues[0] +
               2.0 * tip.firstMoment * tipValues[0] * tipValues[1] +
               tip.inertia * tipValues[1] * tipValues[1];
      double scale = std::sqrt(m / norm2);
      if (shape.derivative(2, 0.0) < 0.0) scale = -scale;
      shape.a *= scale;
      shape.r *= scale;
    }
    // Modal integrals (eq. 24) by quadrature of the tabulated shapes.
    Eigen::MatrixXd phi(rule.nodes.size(), count), curvature(rule.nodes.size(), count);
    Eigen::VectorXd weight(rule.nodes.size()), abscissa(rule.nodes.size());
    for (std::size_t q = 0; q < rule.nodes.size(); ++q) {
      weight(q) = rule.weights[q];
      abscissa(q) = rule.nodes[q];
      for (int j = 0; j < count; ++j) {
        const auto d = shapes_[static_cast<std::size_t>(j)].all(rule.nodes[q]);
        phi(q, j) = d[0];
        curvature(q, j) = d[2];
      }
    }
    const Eigen::VectorXd rhoW = beam.density * weight;
    v_ = phi.transpose() * rhoW;
    w_ = phi.transpose() * rhoW.cwiseProduct(abscissa);
    z_ = phi.transpose() * rhoW.asDiagonal() * phi;
    stiffness_ = beam.rigidity * curvature.transpose() * weight.asDiagonal() * curvature;
    for (int j = 0; j < count; ++j) {
      const auto d = shapes_[static_cast<std::size_t>(j)].all(l);
      tipValue_(j) = d[0];
      tipSlope_(j) = d[1];
    }
  }

  int count() const noexcept { return static_cast<int>(shapes_.size()); }
  const BeamProperties& beam() const noexcept { return beam_; }
  const TipBody& tip() const noexcept { return tip_; }

  /// beta_j [1/m], roots of det F(beta) = 0 (eq. 21).
  const Vector& beta() const noexcept { return beta_; }
  /// omega_j = beta_j^2 sqrt(EI/rho) [rad/s] (eq. 19).
  const Vector& omega() const noexcept { return omega_; }
  /// f_j = omega_j / (2 pi) [Hz].
  Vector frequencyHz() const { return omega_ / (2.0 * M_PI); }
  /// phi_j(l) and phi_j'(l) (the paper's phi_{ij,e}, phi'_{ij,e}).
  const Vector& tipValue() const noexcept { return tipValue_; }
  const Vector& tipSlope() const noexcept { return tipSlope_; }
  /// v_j = integral(rho phi_j) [kg] (eq. 24d).
  const Vector& v() const noexcept { return v_; }
  /// w_j = integral(rho x phi_j) [kg m] (eq. 24e).
  const Vector& w() const noexcept { return w_; }
  /// z_jk = integral(rho phi_j phi_k) [kg] (eq. 24f).
  const Matrix& z() const noexcept { return z_; }
  /// k_jk = integral(EI phi_j'' phi_k'') [N/m] (eq. 24g, corrected).
  const Matrix& stiffness() const noexcept { return stiffness_; }
  /// Link mass m = rho l, first moment m d = m l / 2, inertia J_o = m l^2 / 3 (eq. 24a-c).
  double linkMass() const noexcept { return beam_.mass(); }
  double linkFirstMoment() const noexcept { return 0.5 * beam_.mass() * beam_.length; }
  double linkInertia() const noexcept { return beam_.mass() * beam_.length * beam_.length / 3.0; }

  /// The boundary-weighted Gram matrix z + tip terms; equals m I by construction (eq. 30).
  Matrix orthogonality() const {
    const Vector& p = tipValue_;
    const Vector& dp = tipSlope_;
    Matrix g = z_ + tip_.mass * p * p.transpose() + tip_.inertia * dp * dp.transpose() +
               tip_.firstMoment * (p * dp.transpose() + dp * p.transpose());
    return g;
  }

  /// Mode shape j (0-based).
  const ModeShape& shape(int j) const { return shapes_.at(static_cast<std::size_t>(j)); }

 private:
  void resize(int count) {
    beta_.resize(count);
    omega_.resize(count);
    tipValue_.resize(count);
    tipSlope_.resize(count);
    shapes_.reserve(static_cast<std::size_t>(count));
  }

  BeamProperties beam_;
  TipBody tip_;
  std::vector<ModeShape> shapes_;
  Vector beta_, omega_, tipValue_, tipSlope_, v_, w_;
  Matrix z_, stiffness_;
};

using DynamicModeSet = ModeSet<Eigen::Dynamic>;

}  // namespace flexlink
