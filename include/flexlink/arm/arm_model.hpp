/// \file
/// Arm<Links, Modes...>: the constant part of the closed-form model of a planar n-link
/// flexible arm (paper Secs. II-VI), built once at setup. The evaluation algorithms over it
/// live in dynamics.hpp and kinematics.hpp.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <complex>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "flexlink/arm/composite_terms.hpp"
#include "flexlink/arm/generated_kernel.hpp"
#include "flexlink/arm/inertia_table.hpp"
#include "flexlink/arm/inertia_terms.hpp"
#include "flexlink/arm/nonlinear_terms.hpp"
#include "flexlink/arm/parameters.hpp"
#include "flexlink/beam/mode_set.hpp"
#include "flexlink/core/exception.hpp"

namespace flexlink {

namespace detail {
template <int Links, int... Modes>
constexpr int coordinateCount() {
  static_assert(sizeof...(Modes) >= 1, "Arm needs a mode count (uniform) or one per link");
  static_assert(sizeof...(Modes) == 1 || Links == Eigen::Dynamic ||
                    static_cast<int>(sizeof...(Modes)) == Links,
                "Arm<Links, Modes...>: give one uniform mode count or one count per link");
  if (Links == Eigen::Dynamic) return Eigen::Dynamic;
  constexpr int counts[] = {Modes...};
  int total = Links;
  for (int i = 0; i < Links; ++i) {
    const int m = counts[sizeof...(Modes) == 1 ? 0 : i];
    if (m == Eigen::Dynamic) return Eigen::Dynamic;
    total += m;
  }
  return total;
}
constexpr int plusOne(int n) { return n == Eigen::Dynamic ? Eigen::Dynamic : n + 1; }
constexpr int trigSize(int links) {
  return links == Eigen::Dynamic ? Eigen::Dynamic : 1 + links * (links - 1);
}
constexpr int padToPacket(int size) { return (size + 7) / 8 * 8; }
constexpr int basisSize(int links, int coordinates) {
  return (links == Eigen::Dynamic || coordinates == Eigen::Dynamic)
             ? Eigen::Dynamic
             : trigSize(links) * (1 + coordinates - links);
}
}  // namespace detail

/// Sizes and fixed-size Eigen types of an arm: n links, N = n + sum(m_i) coordinates
/// q = (theta_1..theta_n, delta_11..delta_1m1, ..., delta_n1..delta_nmn) (eq. 25).
template <int Links, int... Modes>
struct ArmTraits {
  static constexpr int links = Links;
  static constexpr int coordinates = detail::coordinateCount<Links, Modes...>();
  static constexpr int joints = detail::plusOne(Links);  // joint points r_1..r_{n+1}
  /// Whether every size is a compile-time constant: the by-value evaluation functions then
  /// allocate nothing and are noexcept; for run-time sizes they allocate (and may throw
  /// std::bad_alloc), and the ArmData overloads are the allocation-free, noexcept path.
  static constexpr bool fixedSize = coordinates != Eigen::Dynamic;

  using Vector = Eigen::Matrix<double, coordinates, 1>;            ///< q, qd, qdd, h
  using Matrix = Eigen::Matrix<double, coordinates, coordinates>;  ///< B, C, K, D
  using JointVector = Eigen::Matrix<double, links, 1>;             ///< u
  using InputMatrix = Eigen::Matrix<double, coordinates, links>;   ///< Q
  using TipJacobian = Eigen::Matrix<double, 2, coordinates>;       ///< d r_{n+1} / dq
  using JointPositions = Eigen::Matrix<double, 2, joints>;         ///< r_1..r_{n+1}
  using AngleTable = Eigen::Matrix<double, joints, joints>;        ///< cos/sin(Theta_v - Theta_u)
  using ThetaVector = Eigen::Matrix<double, joints, 1>;
  /// (1, cos phi_p, sin phi_p, ...) over the link pairs, and the basis of inertia_table.hpp.
  using TrigVector = Eigen::Matrix<double, detail::trigSize(Links), 1>;
  using BasisVector = Eigen::Matrix<double, detail::basisSize(Links, coordinates), 1>;
  /// Entries of the upper triangle of B, row by row.
  static constexpr int upperEntries =
      coordinates == Eigen::Dynamic ? Eigen::Dynamic : coordinates * (coordinates + 1) / 2;
  /// Small fixed-size arms evaluate B as one dense product (coefficients x basis), which
  /// Eigen vectorises; others use the sparse (CSR) table.
  static constexpr bool denseTable = upperEntries != Eigen::Dynamic &&
                                     detail::basisSize(Links, coordinates) != Eigen::Dynamic &&
                                     upperEntries * detail::basisSize(Links, coordinates) <= 4096;
  using UpperVector = Eigen::Matrix<double, upperEntries, 1>;
  /// Row counts padded to whole SIMD packets (8 doubles), so the column combinations of
  /// dynamics.hpp run on full packets with no remainder.
  static constexpr int paddedUpper = denseTable ? detail::padToPacket(upperEntries) : 0;
  using PaddedUpperVector = Eigen::Matrix<double, paddedUpper, 1>;
  /// (upper entry, basis), zero-padded rows, and the indices of its nonzero columns.
  using DenseTable =
      Eigen::Matrix<double, paddedUpper, denseTable ? detail::basisSize(Links, coordinates) : 0>;
  using DenseColumns =
      Eigen::Matrix<int, denseTable ? detail::basisSize(Links, coordinates) : 0, 1>;

  /// First moment P(q) of the arm over (e^{i Theta_k}) x (1, delta) (inertia_terms.hpp).
  static constexpr int deflections =
      coordinates == Eigen::Dynamic ? Eigen::Dynamic : coordinates - links;
  using FirstMomentTable = Eigen::Matrix<std::complex<double>, links, detail::plusOne(deflections)>;

  /// (n, m_1..m_n) as a type, the key of the generated kernel (NoArmSizes if any is dynamic).
  using Sizes = typename detail::ArmSizesOf<coordinates != Eigen::Dynamic, Links, Modes...>::type;

  /// The mode count of link i (0-based), or Eigen::Dynamic.
  static constexpr int modesOf(int i) {
    constexpr int counts[] = {Modes...};
    return counts[sizeof...(Modes) == 1 ? 0 : i];
  }

  /// Size of the block of B over the last link's coordinates (theta_n, delta_n1..delta_nm),
  /// which the first-order model makes constant; forward dynamics eliminates it with its inverse
  /// computed at setup (dynamics.hpp). Eigen::Dynamic for arms sized at run time.
  static constexpr int lastLinkBlock =
      (coordinates == Eigen::Dynamic ||
       modesOf(links == Eigen::Dynamic ? 0 : links - 1) == Eigen::Dynamic)
          ? Eigen::Dynamic
          : 1 + modesOf(links == Eigen::Dynamic ? 0 : links - 1);
  using LastLinkBlock = Eigen::Matrix<double, lastLinkBlock, lastLinkBlock>;
};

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
    n_ = static_cast<int>(parameters.links.size());
    if (Links != Eigen::Dynamic) detail::requireSize("links", n_, Links);
    N_ = n_;
    for (int i = 0; i < n_; ++i) {
      const int m = parameters.links[static_cast<std::size_t>(i)].modes;
      const int expected =
          Traits::modesOf(sizeof...(Modes) == 1 ? 0 : (Links == Eigen::Dynamic ? 0 : i));
      if (expected != Eigen::Dynamic && m != expected) {
        throw DimensionMismatch("links[" + std::to_string(i) + "].modes is " + std::to_string(m) +
                                ", but the arm type fixes " + std::to_string(expected));
      }
      offsets_.push_back(N_);
      modes_.push_back(m);
      N_ += m;
    }
    buildBoundaryConditions();
    buildModes();
    buildConstants();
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
  /// Modal tensors of link i for the nonlinear model (empty for the first-order model).
  const NonlinearLinkTerms& nonlinearTerms(int i) const noexcept {
    return nonlinear_[static_cast<std::size_t>(i)];
  }
  const LinkParameters& link(int i) const noexcept {
    return parameters_.links[static_cast<std::size_t>(i)];
  }
  /// Tip body (M_L, J_L, MD) that bounds link i's mode shapes (eq. 16, 28, 29).
  const TipBody& boundary(int i) const noexcept { return boundary_[static_cast<std::size_t>(i)]; }
  /// Mode set of link i; empty for a rigid link (0 modes).
  const std::optional<DynamicModeSet>& modeSet(int i) const noexcept {
    return modeSets_[static_cast<std::size_t>(i)];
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
  /// Body moments of link i and the constant rotational part of B, for the composite-body
  /// evaluation (composite_dynamics.hpp).
  const CompositeLinkTerms& compositeTerms(int i) const noexcept {
    return composite_[static_cast<std::size_t>(i)];
  }
  const Eigen::MatrixXd& rotationalInertia() const noexcept { return rotational_; }
  /// Dense form (upper-triangle entry x basis) for small fixed-size arms (Traits::denseTable),
  /// and its nonzero columns (basis functions that occur in B), the first denseActiveCount().
  const typename Traits::DenseTable& denseInertiaTable() const noexcept { return dense_; }
  const typename Traits::DenseColumns& denseActiveColumns() const noexcept { return active_; }
  int denseActiveCount() const noexcept { return activeCount_; }

  /// True if B and h are evaluated by the generated kernel (the default when one exists for the
  /// arm's sizes), false if by the coefficient table.
  bool usesGeneratedKernel() const noexcept { return kernelEnabled_; }
  /// Chooses the kernel or the table (e.g. to compare them); throws InvalidParameter if no
  /// kernel exists for these sizes or it does not hold every coefficient of this arm.
  void useGeneratedKernel(bool enable) {
    if (enable && isNonlinear()) {
      throw InvalidParameter("generated kernel: it evaluates the first-order model only");
    }
    if (enable && !kernelCovers_) {
      throw InvalidParameter(
          Kernel::available ? "generated kernel: this arm has a coefficient outside its pattern"
                            : "generated kernel: none for an arm of these sizes");
    }
    kernelEnabled_ = enable;
  }
  /// True if B and h are evaluated by composite bodies (composite_dynamics.hpp): the default for
  /// first-order arms without a kernel whose coefficient table has more than
  /// compositeTermsPerCoordinate terms per coordinate (bench: above that the table costs more).
  bool usesCompositeBodies() const noexcept { return compositeEnabled_ && !kernelEnabled_; }
  /// Chooses composite bodies (true) or the coefficient table (false) for arms without a kernel
  /// in use; both give the same B and h to rounding.
  void useCompositeBodies(bool enable) noexcept { compositeEnabled_ = enable && !isNonlinear(); }
  static constexpr int compositeTermsPerCoordinate = 150;
  /// The kernel's coefficients, in the order of Kernel::upper / Kernel::basis.
  const std::array<double, Kernel::terms>& kernelCoefficients() const noexcept { return kernel_; }

  /// Inverse of the constant block of B over the last link's coordinates (theta_n, then
  /// delta_n1..delta_nm; Traits::lastLinkBlock), and whether forward dynamics uses it (fixed
  /// sizes with a positive definite block; always for a valid arm).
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
  void buildBoundaryConditions() {
    const auto& links = parameters_.links;
    std::vector<double> ref = parameters_.boundary.referenceAngles;
    if (ref.empty()) ref.assign(static_cast<std::size_t>(n_), 0.0);
    const Payload& payload = parameters_.payload;
    for (int i = 0; i < n_; ++i) {
      // Rigid, undeformed distal chain in the tip frame of link i (x along link i).
      TipBody tip;
      double firstMoment = 0.0;
      std::complex<double> joint(0.0, 0.0);
      double heading = 0.0;
      for (int k = i + 1; k < n_; ++k) {
        const LinkParameters& L = links[static_cast<std::size_t>(k)];
        heading += ref[static_cast<std::size_t>(k)];
        const std::complex<double> dir = std::polar(1.0, heading);
        const double m = L.mass();
        tip.mass += L.hubMass + m;
        tip.inertia += L.hubInertia + L.hubMass * std::norm(joint);
        tip.inertia += m * L.length * L.length / 3.0 + m * std::norm(joint) +
                       m * L.length * std::real(std::conj(joint) * dir);
        firstMoment += L.hubMass * joint.real() + m * (joint.real() + 0.5 * L.length * dir.real());
        joint += L.length * dir;
      }
      tip.mass += payload.mass;
      tip.inertia += payload.inertia + payload.mass * std::norm(joint);
      firstMoment += payload.mass * joint.real();
      tip.firstMoment =
          parameters_.boundary.firstMoment == BoundaryConditions::FirstMoment::ExactAtReference
              ? firstMoment
              : 0.0;
      boundary_.push_back(tip);
    }
  }

  void buildModes() {
    for (int i = 0; i < n_; ++i) {
      const LinkParameters& L = link(i);
      if (modes_[static_cast<std::size_t>(i)] == 0) {
        modeSets_.emplace_back(std::nullopt);
        continue;
      }
      const TipBody& tip = boundary_[static_cast<std::size_t>(i)];
      try {
        modeSets_.emplace_back(DynamicModeSet(BeamProperties{L.length, L.density, L.rigidity}, tip,
                                              modes_[static_cast<std::size_t>(i)]));
      } catch (const Error& e) {  // name the link and the tip body it was bounded by
        throw InvalidParameter(
            "links[" + std::to_string(i) + "]: the modes of the link (tip body " + "M_L = " +
            detail::formatValue(tip.mass) + " kg, J_L = " + detail::formatValue(tip.inertia) +
            " kg m^2 from the distal " + "chain) cannot be computed: " + e.what());
      }
    }
  }

  void buildConstants() {
    tipValue_ = Vector::Zero(N_);
    tipSlope_ = Vector::Zero(N_);
    stiffness_ = Vector::Zero(N_);
    linkOf_.assign(static_cast<std::size_t>(N_), -1);
    std::vector<LinkInertiaData> data;
    for (int i = 0; i < n_; ++i) {
      const LinkParameters& L = link(i);
      LinkInertiaData d;
      d.length = L.length;
      d.mass = L.mass();
      d.firstMoment = 0.5 * L.mass() * L.length;
      d.secondMoment = L.mass() * L.length * L.length / 3.0;
      d.tipPointMass = (i + 1 < n_) ? link(i + 1).hubMass : parameters_.payload.mass;
      d.hubInertia = L.hubInertia;
      d.offset = offset(i);
      const int m = modes(i);
      d.tipValue = Eigen::VectorXd::Zero(m);
      d.tipSlope = Eigen::VectorXd::Zero(m);
      d.v = Eigen::VectorXd::Zero(m);
      d.w = Eigen::VectorXd::Zero(m);
      d.z = Eigen::MatrixXd::Zero(m, m);
      if (const auto& set = modeSet(i)) {
        d.tipValue = set->tipValue();
        d.tipSlope = set->tipSlope();
        d.v = set->v();
        d.w = set->w();
        d.z = set->z();
        for (int j = 0; j < m; ++j) {
          tipValue_(d.offset + j) = d.tipValue(j);
          tipSlope_(d.offset + j) = d.tipSlope(j);
          stiffness_(d.offset + j) = set->omega()(j) * set->omega()(j) * L.mass();
          linkOf_[static_cast<std::size_t>(d.offset + j)] = i;
        }
      }
      data.push_back(d);
    }
    // The constant coefficients of B (eq. 32 generalised), compiled into the table.
    table_ = InertiaTable::compile(expandInertia(data, parameters_.payload.inertia, N_), n_, N_);
    composite_ = compositeLinkTerms(data);
    compositeEnabled_ = static_cast<long>(table_.coefficient.size()) >
                        static_cast<long>(compositeTermsPerCoordinate) * N_;
    rotational_ = expandRotationalInertia(data, parameters_.payload.inertia, N_);
    firstMoment_ = expandFirstMoment(data, N_);
    if constexpr (Traits::denseTable) {
      dense_.setZero();
      for (int e = 0; e < table_.entries(); ++e) {
        const int r = table_.entryRow[static_cast<std::size_t>(e)],
                  c = table_.entryCol[static_cast<std::size_t>(e)];
        const int upper = r * N_ - r * (r - 1) / 2 + (c - r);  // row-major upper-triangle index
        for (int t = table_.entryStart[static_cast<std::size_t>(e)];
             t < table_.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
          dense_(upper, table_.basisIndex[static_cast<std::size_t>(t)]) +=
              table_.coefficient[static_cast<std::size_t>(t)];
        }
      }
      active_.setZero();
      activeCount_ = 0;
      for (int c = 0; c < dense_.cols(); ++c) {
        if (!dense_.col(c).isZero(0.0)) active_(activeCount_++) = c;
      }
    }
    buildKernelCoefficients();
    buildLastLinkBlock();
    if (isNonlinear()) {  // B varies over the last link too, and the kernel is first-order
      kernelEnabled_ = false;
      compositeEnabled_ = false;
      eliminateLastLink_ = false;
      for (int i = 0; i < n_; ++i) {
        const auto& set = modeSet(i);
        nonlinear_.push_back(nonlinearLinkTerms(link(i), offset(i), set ? &*set : nullptr));
      }
    }
    input_ = InputMatrix::Zero(N_, n_);
    for (int i = 0; i < n_; ++i) input_(i, i) = 1.0;
    buildDamping();
  }

  /// Places the table's coefficients in the kernel's slots; the kernel is used only if every
  /// nonzero coefficient has a slot (it always should: the pattern is the generic arm's).
  void buildKernelCoefficients() {
    if constexpr (Kernel::available) {          // discarded for sizes without a kernel
      std::map<std::pair<int, int>, int> slot;  // (upper entry, basis index) -> coefficient
      for (int t = 0; t < Kernel::terms; ++t) {
        slot[{Kernel::upper[static_cast<std::size_t>(t)],
              Kernel::basis[static_cast<std::size_t>(t)]}] = t;
      }
      kernel_.fill(0.0);
      kernelCovers_ = true;
      for (int e = 0; e < table_.entries(); ++e) {
        const int r = table_.entryRow[static_cast<std::size_t>(e)],
                  c = table_.entryCol[static_cast<std::size_t>(e)];
        const int upper = r * N_ - r * (r - 1) / 2 + (c - r);
        for (int t = table_.entryStart[static_cast<std::size_t>(e)];
             t < table_.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
          const auto it = slot.find({upper, table_.basisIndex[static_cast<std::size_t>(t)]});
          if (it == slot.end()) {
            kernelCovers_ = false;
          } else {
            kernel_[static_cast<std::size_t>(it->second)] +=
                table_.coefficient[static_cast<std::size_t>(t)];
          }
        }
      }
      kernelEnabled_ = kernelCovers_;
    }
  }

  /// The block of B over theta_n and delta_n*: constant if every term of its entries is on the
  /// basis function 1 (inertia_table.hpp); then its inverse is formed once here.
  void buildLastLinkBlock() {
    if constexpr (Traits::lastLinkBlock != Eigen::Dynamic) {
      constexpr int S = Traits::lastLinkBlock;
      const auto blockIndex = [&](int coordinate) {  // position in (theta_n, delta_n*), or -1
        if (coordinate == n_ - 1) return 0;
        return coordinate >= N_ - (S - 1) ? coordinate - (N_ - S) : -1;
      };
      typename Traits::LastLinkBlock block = Traits::LastLinkBlock::Zero();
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
      const Eigen::LLT<typename Traits::LastLinkBlock> llt(block);
      eliminateLastLink_ = constant && llt.info() == Eigen::Success;
      if (eliminateLastLink_) {
        lastBlockInverse_ = llt.solve(Traits::LastLinkBlock::Identity());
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
  typename Traits::DenseTable dense_;
  typename Traits::DenseColumns active_;
  int activeCount_ = 0;
  std::array<double, Kernel::terms> kernel_{};
  bool kernelCovers_ = false;
  bool kernelEnabled_ = false;
  bool compositeEnabled_ = false;
  typename Traits::LastLinkBlock lastBlockInverse_;
  bool eliminateLastLink_ = false;
  typename Traits::FirstMomentTable firstMoment_;
  std::vector<NonlinearLinkTerms> nonlinear_;
  std::vector<CompositeLinkTerms> composite_;
  Eigen::MatrixXd rotational_;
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
