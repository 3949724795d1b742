/// \file
/// Arm<Links, Modes...>: the constant part of the closed-form model of a planar n-link
/// flexible arm (paper Secs. II-VI), built once at setup: sizes (arm_traits.hpp), the tip
/// bodies and mode sets of the distal chain, K and the coefficient tables (arm_setup.hpp, the
/// part that does not depend on the sizes), D, Q and the kernel's coefficients. The evaluation
/// algorithms over it live in dynamics.hpp and kinematics.hpp.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "flexlink/arm/arm_setup.hpp"
#include "flexlink/arm/arm_traits.hpp"
#include "flexlink/arm/composite_terms.hpp"
#include "flexlink/arm/generated_kernel.hpp"
#include "flexlink/arm/inertia_table.hpp"
#include "flexlink/arm/nonlinear_terms.hpp"
#include "flexlink/arm/parameters.hpp"
#include "flexlink/beam/mode_set.hpp"
#include "flexlink/core/cholesky.hpp"
#include "flexlink/core/exception.hpp"

namespace flexlink {

/// Model constants of a planar flexible arm. Construct once from ArmParameters (throws on bad
/// input); then every evaluation function is noexcept and, for fixed sizes, allocation-free.
///
/// \tparam Links number of links n, or Eigen::Dynamic
/// \tparam Modes one mode count for every link, or one per link (Eigen::Dynamic allowed)
template <int Links, int... Modes>
class Arm {
 public:
  using Traits = ArmTraits<Links, Modes...>;
  using Vector = typename Traits::Vector;
  using Matrix = typename Traits::Matrix;
  using JointVector = typename Traits::JointVector;
  using InputMatrix = typename Traits::InputMatrix;
  /// Straight-line kernel of B and h for this arm's sizes (generated_kernel.hpp), if any.
  using Kernel = GeneratedKernel<typename Traits::Sizes>;

  explicit Arm(const ArmParameters& parameters) : parameters_(parameters) {
    parameters.validate();
    const int n = static_cast<int>(parameters.links.size());
    if (Links != Eigen::Dynamic) detail::requireSize("links", n, Links);
    for (int i = 0; i < n; ++i) {
      const int m = parameters.links[static_cast<std::size_t>(i)].modes;
      const int expected =
          Traits::modesOf(sizeof...(Modes) == 1 ? 0 : (Links == Eigen::Dynamic ? 0 : i));
      if (expected != Eigen::Dynamic && m != expected) {
        throw DimensionMismatch("links[" + std::to_string(i) + "].modes is " + std::to_string(m) +
                                ", but the arm type fixes " + std::to_string(expected));
      }
    }
    buildConstants(detail::buildArmSetup(parameters_));
  }

  /// Number of links n and of coordinates N = n + sum m_i.
  int links() const noexcept { return n_; }
  int coordinates() const noexcept { return N_; }
  /// m_i and the index of delta_i1 in q, for link i (0-based).
  int modes(int link) const noexcept { return modes_[static_cast<std::size_t>(link)]; }
  int offset(int link) const noexcept { return offsets_[static_cast<std::size_t>(link)]; }

  const ArmParameters& parameters() const noexcept { return parameters_; }
  /// The equations of motion this arm evaluates (ArmParameters::model).
  ArmModel model() const noexcept { return parameters_.model; }
  bool isNonlinear() const noexcept { return parameters_.model == ArmModel::Nonlinear; }
  bool isGeometricallyExact() const noexcept {
    return parameters_.model == ArmModel::GeometricallyExact;
  }
  /// True if B and h come from the recursion over the links (nonlinear_dynamics.hpp): the
  /// nonlinear and the geometrically exact models; false for the first-order model.
  bool usesRecursion() const noexcept { return parameters_.model != ArmModel::FirstOrder; }
  /// Quadrature and mode slopes of link i for the geometrically exact model (else empty).
  const ExactLinkTerms& exactTerms(int i) const noexcept {
    return exact_[static_cast<std::size_t>(i)];
  }
  /// Modal tensors of link i for the nonlinear model (empty for the first-order model).
  const NonlinearLinkTerms& nonlinearTerms(int i) const noexcept {
    return nonlinear_[static_cast<std::size_t>(i)];
  }
  const LinkParameters& link(int i) const noexcept {
    return parameters_.links[static_cast<std::size_t>(i)];
  }
  /// Tip body (M_L, J_L, MD) that bounds link i's mode shapes (eq. 16, 28, 29).
  const TipBody& boundary(int i) const noexcept { return boundary_[static_cast<std::size_t>(i)]; }
  /// True if link i is flexible (at least one mode), false for a rigid link.
  bool isFlexible(int i) const noexcept {
    return modeSets_[static_cast<std::size_t>(i)].has_value();
  }
  /// Mode set of link i (roots, frequencies, shapes, modal integrals); throws InvalidParameter
  /// for a rigid link (isFlexible(i) false), which has none.
  const DynamicModeSet& modeSet(int i) const {
    const auto& set = modeSets_[static_cast<std::size_t>(i)];
    if (!set) {
      throw InvalidParameter("links[" + std::to_string(i) + "] is rigid (0 modes): no mode set");
    }
    return *set;
  }
  /// phi_ij(l_i) and phi'_ij(l_i) placed at the coordinates of delta_ij (0 at joint angles).
  const Vector& tipValues() const noexcept { return tipValue_; }
  const Vector& tipSlopes() const noexcept { return tipSlope_; }
  /// Link of coordinate k (for a deflection coordinate), -1 for a joint angle.
  int linkOfCoordinate(int k) const noexcept { return linkOf_[static_cast<std::size_t>(k)]; }

  /// K = diag(0, ..., omega_ij^2 m_i) (eq. 35), as its diagonal.
  const Vector& stiffness() const noexcept { return stiffness_; }
  /// D: joint viscous friction and link structural damping (eq. 25), diagonal.
  const Matrix& damping() const noexcept { return damping_; }
  /// The diagonal of D (D is diagonal by construction).
  const Vector& dampingDiagonal() const noexcept { return dampingDiagonal_; }
  /// Q = [I_n 0]^T (eq. 25).
  const InputMatrix& inputMatrix() const noexcept { return input_; }
  /// The same coefficients compiled for evaluation (inertia_table.hpp).
  const InertiaTable& inertiaTable() const noexcept { return table_; }
  /// Body moments of link i and the constant part of B (rotational inertias, modal masses),
  /// for the composite-body evaluation (composite_dynamics.hpp).
  const CompositeLinkTerms& compositeTerms(int i) const noexcept {
    return composite_[static_cast<std::size_t>(i)];
  }
  const Eigen::MatrixXd& constantInertia() const noexcept { return constantInertia_; }
  /// Dense form (upper-triangle entry x basis) for small fixed-size arms (Traits::denseTable;
  /// kept on the heap, shared by copies of the arm: up to 32 KB), and its nonzero columns (basis
  /// functions that occur in B), the first denseActiveCount().
  const typename Traits::DenseTable& denseInertiaTable() const noexcept {
    eigen_assert(dense_ && "denseInertiaTable: arms with Traits::denseTable only");
    return *dense_;
  }
  const typename Traits::DenseColumns& denseActiveColumns() const noexcept { return active_; }
  int denseActiveCount() const noexcept { return activeCount_; }

  /// True if plan::Automatic (evaluation_plan.hpp) evaluates B and h by the generated kernel:
  /// a first-order arm whose sizes, fixed by the type or given at run time, have one.
  bool usesGeneratedKernel() const noexcept { return kernelEnabled_; }
  /// True if plan::Automatic evaluates B and h by composite bodies (composite_dynamics.hpp): a
  /// first-order arm without a kernel whose coefficient table has more than
  /// compositeTermsPerCoordinate terms per coordinate (bench: above that the table costs more;
  /// 5x1 has 100 and the table wins, 4x2 has 118 and composite bodies win). Other plans are
  /// chosen by type (createData<plan::Table>(arm), ...).
  bool usesCompositeBodies() const noexcept { return compositeEnabled_ && !kernelEnabled_; }
  static constexpr int compositeTermsPerCoordinate = 110;
  /// The kernel's coefficients, in the order of Kernel::upper / Kernel::basis.
  const std::array<double, Kernel::terms>& kernelCoefficients() const noexcept { return kernel_; }
  /// For run-time sizes: the position of the arm's sizes in GeneratedKernelSizes (-1 if none has
  /// a kernel) and the kernel's coefficients (empty if none).
  int runTimeKernelIndex() const noexcept { return runTimeKernel_; }
  const std::vector<double>& runTimeKernelCoefficients() const noexcept {
    return runTimeCoefficients_;
  }

  /// Inverse of the constant block of B over the last link's coordinates (theta_n, then
  /// delta_n1..delta_nm; Traits::lastLinkBlock), and whether forward dynamics uses it (first-order
  /// model, fixed sizes or run-time sizes of GeneratedKernelSizes, a positive definite block:
  /// always for a valid arm of those sizes).
  const typename Traits::LastLinkBlock& lastLinkBlockInverse() const noexcept {
    return lastBlockInverse_;
  }
  bool eliminatesLastLink() const noexcept { return eliminateLastLink_; }

  /// Gravity acceleration g_x + i g_y in the base frame (0 for the horizontal arm).
  std::complex<double> gravity() const noexcept {
    return {parameters_.gravity[0], parameters_.gravity[1]};
  }
  bool hasGravity() const noexcept { return parameters_.hasGravity(); }
  /// Coefficients of the arm's first moment P(q), the source of the gravitational potential
  /// U = -Re[conj(g) P(q)] (gravity.hpp); rows Theta_1..Theta_n, columns (1, delta).
  const typename Traits::FirstMomentTable& firstMomentTable() const noexcept {
    return firstMoment_;
  }

  /// Replaces the damping matrix (diagonal entries), e.g. for a simulation scenario.
  void setDamping(const Damping& damping) {
    ArmParameters p = parameters_;
    p.damping = damping;
    p.validate();
    parameters_.damping = damping;
    buildDamping();
  }

  /// Checks that q has N entries (throws DimensionMismatch naming `name`).
  template <class Derived>
  void checkCoordinates(const Eigen::MatrixBase<Derived>& q, const std::string& name = "q") const {
    detail::requireSize(name, static_cast<long>(q.size()), N_);
  }

 private:
  /// The size-independent setup (arm_setup.hpp) moved into this arm's types, then what depends
  /// on the sizes: the dense table, the kernel's coefficients, the last link's block.
  void buildConstants(ArmSetup&& setup) {
    n_ = setup.links;
    N_ = setup.coordinates;
    offsets_ = std::move(setup.offsets);
    modes_ = std::move(setup.modes);
    linkOf_ = std::move(setup.linkOf);
    boundary_ = std::move(setup.boundary);
    modeSets_ = std::move(setup.modeSets);
    tipValue_ = setup.tipValue;
    tipSlope_ = setup.tipSlope;
    stiffness_ = setup.stiffness;
    table_ = std::move(setup.table);
    composite_ = std::move(setup.composite);
    constantInertia_ = std::move(setup.constantInertia);
    firstMoment_ = setup.firstMoment;
    nonlinear_ = std::move(setup.nonlinear);
    exact_ = std::move(setup.exact);
    compositeEnabled_ = static_cast<long>(table_.coefficient.size()) >
                        static_cast<long>(compositeTermsPerCoordinate) * N_;
    if constexpr (Traits::denseTable) {
      auto table = std::make_shared<typename Traits::DenseTable>();
      typename Traits::DenseTable& dense = *table;
      dense.setZero();
      for (int e = 0; e < table_.entries(); ++e) {
        const int upper = table_.upperIndexOf(e);
        for (int t = table_.entryStart[static_cast<std::size_t>(e)];
             t < table_.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
          dense(upper, table_.basisIndex[static_cast<std::size_t>(t)]) +=
              table_.coefficient[static_cast<std::size_t>(t)];
        }
      }
      active_.setZero();
      activeCount_ = 0;
      for (int c = 0; c < dense.cols(); ++c) {
        if (!dense.col(c).isZero(0.0)) active_(activeCount_++) = c;
      }
      dense_ = std::move(table);
    }
    buildKernelCoefficients();
    buildLastLinkBlock();
    if (usesRecursion()) {  // B varies over the last link too, and the kernel is first-order
      kernelEnabled_ = false;
      compositeEnabled_ = false;
      eliminateLastLink_ = false;
    }
    input_ = InputMatrix::Zero(N_, n_);
    for (int i = 0; i < n_; ++i) input_(i, i) = 1.0;
    buildDamping();
  }

  /// Places the table's coefficients in the kernel's slots; the kernel is used only if every
  /// nonzero coefficient has a slot (it always should: the pattern is the generic arm's). A
  /// fixed-size arm has its kernel by type; an arm with run-time sizes looks up the kernel of
  /// the sizes it was given (generatedKernelIndex).
  void buildKernelCoefficients() {
    if constexpr (Kernel::available) {  // discarded for sizes without a kernel
      // (plan::Automatic compiles only the kernel for these sizes: it must hold every term)
      if (!fillKernelCoefficients(Kernel::upper.data(), Kernel::basis.data(), Kernel::terms,
                                  kernel_.data())) {
        throw InvalidParameter(
            "generated kernel: a coefficient of this arm is outside the pattern of its sizes "
            "(regenerate the kernels: CONTRIBUTING.md)");
      }
      kernelEnabled_ = true;
    } else if constexpr (!Traits::fixedSize) {
      runTimeKernel_ = generatedKernelIndex(modes_);
      visitGeneratedKernel(runTimeKernel_, [&](auto* kernel) {
        using K = std::remove_pointer_t<decltype(kernel)>;
        runTimeCoefficients_.assign(static_cast<std::size_t>(K::terms), 0.0);
        kernelEnabled_ = fillKernelCoefficients(K::upper.data(), K::basis.data(), K::terms,
                                                runTimeCoefficients_.data());
      });
    }
  }

  /// Sums the table's terms into out[t] for the kernel pattern (upper[t], basis[t]); false if a
  /// term has no slot.
  bool fillKernelCoefficients(const int* upper, const int* basis, int terms, double* out) const {
    std::map<std::pair<int, int>, int> slot;  // (upper entry, basis index) -> coefficient
    for (int t = 0; t < terms; ++t) slot[{upper[t], basis[t]}] = t;
    std::fill(out, out + terms, 0.0);
    bool covers = true;
    for (int e = 0; e < table_.entries(); ++e) {
      const int entry = table_.upperIndexOf(e);
      for (int t = table_.entryStart[static_cast<std::size_t>(e)];
           t < table_.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
        const auto it = slot.find({entry, table_.basisIndex[static_cast<std::size_t>(t)]});
        if (it == slot.end()) {
          covers = false;
        } else {
          out[it->second] += table_.coefficient[static_cast<std::size_t>(t)];
        }
      }
    }
    return covers;
  }

  /// The block of B over theta_n and delta_n*: constant if every term of its entries is on the
  /// basis function 1 (inertia_table.hpp); then its inverse is formed once here.
  // Arms sized at run time eliminate the block only for the sizes of GeneratedKernelSizes, for
  // which InertiaFactor has the fixed-size elimination.
  void buildLastLinkBlock() {
    constexpr int FixedS = Traits::lastLinkBlock;
    if constexpr (FixedS == Eigen::Dynamic) {
      if (runTimeKernel_ < 0) return;
    }
    const int S = FixedS != Eigen::Dynamic ? FixedS : 1 + modes_.back();
    const auto blockIndex = [&](int coordinate) {  // position in (theta_n, delta_n*), or -1
      if (coordinate == n_ - 1) return 0;
      return coordinate >= N_ - (S - 1) ? coordinate - (N_ - S) : -1;
    };
    typename Traits::LastLinkBlock block = Traits::LastLinkBlock::Zero(S, S);
    bool constant = true;
    for (int e = 0; e < table_.entries(); ++e) {
      const int r = blockIndex(table_.entryRow[static_cast<std::size_t>(e)]),
                c = blockIndex(table_.entryCol[static_cast<std::size_t>(e)]);
      if (r < 0 || c < 0) continue;
      for (int t = table_.entryStart[static_cast<std::size_t>(e)];
           t < table_.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
        if (table_.basisIndex[static_cast<std::size_t>(t)] != 0) constant = false;
        block(r, c) += table_.coefficient[static_cast<std::size_t>(t)];
      }
      block(c, r) = block(r, c);
    }
    SpdFactor<FixedS> factor(S);  // (the unrolled factorisation: Eigen's LLT compiles far slower)
    eliminateLastLink_ = constant && factor.factor(block);
    if (eliminateLastLink_) {  // column by column (g++ 12 -O1 warns on the many-column solve)
      lastBlockInverse_.resize(S, S);
      Eigen::Matrix<double, FixedS, 1> column(S);
      for (int c = 0; c < S; ++c) {
        column.setZero();
        column(c) = 1.0;
        factor.solveInPlace(column);
        lastBlockInverse_.col(c) = column;
      }
    }
  }

  void buildDamping() {
    const Damping& d = parameters_.damping;
    damping_ = Matrix::Zero(N_, N_);
    for (int i = 0; i < n_ && !d.joint.empty(); ++i)
      damping_(i, i) = d.joint[static_cast<std::size_t>(i)];
    for (int k = n_; k < N_; ++k) {
      const int i = linkOf_[static_cast<std::size_t>(k)];
      switch (d.structural) {
        case Damping::Structural::None:
          break;
        case Damping::Structural::SqrtStiffness:
          damping_(k, k) = d.value * std::sqrt(stiffness_(k));
          break;
        case Damping::Structural::ModalRatio:
          damping_(k, k) = 2.0 * d.value * std::sqrt(stiffness_(k) * link(i).mass());
          break;
      }
    }
    dampingDiagonal_ = damping_.diagonal();
  }

  ArmParameters parameters_;
  int n_ = 0;
  int N_ = 0;
  std::vector<int> offsets_, modes_, linkOf_;
  std::vector<TipBody> boundary_;
  std::vector<std::optional<DynamicModeSet>> modeSets_;
  Vector tipValue_, tipSlope_, stiffness_;
  Matrix damping_;
  Vector dampingDiagonal_;
  InputMatrix input_;
  InertiaTable table_;
  std::shared_ptr<const typename Traits::DenseTable> dense_;  // (constant after setup)
  typename Traits::DenseColumns active_;
  int activeCount_ = 0;
  std::array<double, Kernel::terms> kernel_{};
  int runTimeKernel_ = -1;
  std::vector<double> runTimeCoefficients_;
  bool kernelEnabled_ = false;
  bool compositeEnabled_ = false;
  typename Traits::LastLinkBlock lastBlockInverse_;
  bool eliminateLastLink_ = false;
  typename Traits::FirstMomentTable firstMoment_;
  std::vector<NonlinearLinkTerms> nonlinear_;
  std::vector<ExactLinkTerms> exact_;
  std::vector<CompositeLinkTerms> composite_;
  Eigen::MatrixXd constantInertia_;
};

/// Name of coordinate k of q: "theta1".."thetan", then "delta1_1".."deltan_mn" (the CLI's
/// CSV columns and the regressor's parameter names).
template <class ArmT>
std::string coordinateName(const ArmT& arm, int k) {
  if (k < arm.links()) return "theta" + std::to_string(k + 1);
  const int i = arm.linkOfCoordinate(k);
  return "delta" + std::to_string(i + 1) + "_" + std::to_string(k - arm.offset(i) + 1);
}

/// An arm whose sizes are known only at run time (e.g. read from a YAML file).
using DynamicArm = Arm<Eigen::Dynamic, Eigen::Dynamic>;

}  // namespace flexlink
