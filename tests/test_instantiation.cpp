// Explicit instantiation of every class template and of the algorithms for a few sizes, so
// that every member compiles (this file is built as C++17 and as C++20).
#include <catch2/catch.hpp>

#include "flexlink/flexlink.hpp"
#include "flexlink/joints/elastic_joint_derivatives.hpp"
#include "flexlink/joints/elastic_joint_dynamics.hpp"
#include "flexlink/joints/elastic_joint_linearization.hpp"
#include "flexlink/simulate/inputs.hpp"
#include "flexlink/simulate/paper_runs.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "flexlink/simulate/trajectory.hpp"

namespace flexlink {
template class ModeSet<1>;
template class ModeSet<5>;
template class ModeSet<Eigen::Dynamic>;
template class Arm<2, 2>;
template class Arm<3, 1, 2, 3>;
template class Arm<1, 0>;
template class Arm<Eigen::Dynamic, Eigen::Dynamic>;
template class TorqueProfile<2>;
template class TorqueProfile<Eigen::Dynamic>;
template struct Trajectory<Arm<2, 2>>;
template struct Trajectory<DynamicArm>;
template struct StaticEquilibrium<Arm<2, 2>>;
template struct StaticEquilibrium<DynamicArm>;
template struct Linearization<Arm<2, 2>>;
// the workspaces: every plan a fixed size can take, and the run-time sizes' automatic one
template struct ArmData<Arm<2, 2>>;
template struct ArmData<Arm<2, 2>, plan::Kernel>;
template struct ArmData<Arm<2, 2>, plan::Table>;
template struct ArmData<Arm<2, 2>, plan::Composite>;
template struct ArmData<Arm<2, 2>, plan::Nonlinear>;
template struct ArmData<DynamicArm>;
template struct DerivativesData<Arm<2, 2>>;
template struct DerivativesData<DynamicArm>;
template struct Rk4Data<Arm<2, 2>>;
template class ElasticJointArm<Arm<2, 2>>;
template class ElasticJointArm<DynamicArm>;
template struct ArmData<ElasticJointArm<Arm<2, 2>>>;
template struct Trajectory<ElasticJointArm<Arm<2, 2>>>;
using E22 = ElasticJointArm<Arm<2, 2>>;
template bool forwardDynamics(const E22&, ArmData<E22>&, const Eigen::MatrixBase<E22::Vector>&,
                              const Eigen::MatrixBase<E22::Vector>&,
                              const Eigen::MatrixBase<Eigen::Vector2d>&) noexcept;
template double totalEnergy(const E22&, const Eigen::MatrixBase<E22::Vector>&,
                            const Eigen::MatrixBase<E22::Vector>&) noexcept;
template StaticEquilibrium<E22> holdingEquilibrium(const E22&,
                                                   const Eigen::MatrixBase<Eigen::Vector2d>&,
                                                   const NewtonOptions&);
template Linearization<E22> linearize(const E22&, const Eigen::MatrixBase<E22::Vector>&,
                                      const Eigen::MatrixBase<Eigen::Vector2d>&);
template ArmModes armModes(const E22&, const Eigen::MatrixBase<E22::Vector>&, bool);
template E22::Vector inverseDynamics(const E22&, const Eigen::MatrixBase<E22::Vector>&,
                                     const Eigen::MatrixBase<E22::Vector>&,
                                     const Eigen::MatrixBase<E22::Vector>&);
template bool forwardDynamicsDerivatives(const E22&, const Eigen::MatrixBase<E22::Vector>&,
                                         const Eigen::MatrixBase<E22::Vector>&,
                                         const Eigen::MatrixBase<Eigen::Vector2d>&,
                                         ForwardDynamicsDerivatives<E22>&);

using A22 = Arm<2, 2>;
template A22::Matrix inertia(const A22&, const Eigen::MatrixBase<A22::Vector>&) noexcept;
template A22::Vector bias(const A22&, const Eigen::MatrixBase<A22::Vector>&,
                          const Eigen::MatrixBase<A22::Vector>&) noexcept;
template A22::Matrix coriolisMatrix(const A22&, const Eigen::MatrixBase<A22::Vector>&,
                                    const Eigen::MatrixBase<A22::Vector>&) noexcept;
template A22::Vector forwardDynamics(const A22&, const Eigen::MatrixBase<A22::Vector>&,
                                     const Eigen::MatrixBase<A22::Vector>&,
                                     const Eigen::MatrixBase<Eigen::Vector2d>&) noexcept;
template A22::Traits::TipJacobian tipJacobian(const A22&,
                                              const Eigen::MatrixBase<A22::Vector>&) noexcept;
template A22::Vector generalizedGravity(const A22&, const Eigen::MatrixBase<A22::Vector>&) noexcept;
template A22::Matrix gravityStiffness(const A22&, const Eigen::MatrixBase<A22::Vector>&) noexcept;
template StaticEquilibrium<A22> holdingEquilibrium(const A22&,
                                                   const Eigen::MatrixBase<Eigen::Vector2d>&,
                                                   const NewtonOptions&);
template StaticEquilibrium<DynamicArm> holdingEquilibrium(const DynamicArm&,
                                                          const Eigen::MatrixBase<Eigen::VectorXd>&,
                                                          const NewtonOptions&);
// through the workspaces (noexcept for run-time sizes too). DynamicArm's forward dynamics and its
// derivatives dispatch to all 13 generated kernels; the former is compiled with g++ in the CLI's
// loaded_arm.cpp, and both here would make this unit 1.7x as long (g++ ASan: 219 s without the
// workspaces, 297-335 s with what is here, 368 s with both).
template bool forwardDynamics(const A22&, ArmData<A22>&, const Eigen::MatrixBase<A22::Vector>&,
                              const Eigen::MatrixBase<A22::Vector>&,
                              const Eigen::MatrixBase<Eigen::Vector2d>&) noexcept;
template bool forwardDynamicsDerivatives(const A22&, DerivativesData<A22>&,
                                         const Eigen::MatrixBase<A22::Vector>&,
                                         const Eigen::MatrixBase<A22::Vector>&,
                                         const Eigen::MatrixBase<Eigen::Vector2d>&) noexcept;
template void inverseDynamicsDerivatives(const A22&, DerivativesData<A22>&,
                                         const Eigen::MatrixBase<A22::Vector>&,
                                         const Eigen::MatrixBase<A22::Vector>&,
                                         const Eigen::MatrixBase<A22::Vector>&) noexcept;
template void inverseDynamicsDerivatives(const DynamicArm&, DerivativesData<DynamicArm>&,
                                         const Eigen::MatrixBase<Eigen::VectorXd>&,
                                         const Eigen::MatrixBase<Eigen::VectorXd>&,
                                         const Eigen::MatrixBase<Eigen::VectorXd>&) noexcept;
template const A22::Matrix& coriolisMatrix(const A22&, DerivativesData<A22>&,
                                           const Eigen::MatrixBase<A22::Vector>&,
                                           const Eigen::MatrixBase<A22::Vector>&) noexcept;
template const DynamicArm::Matrix& coriolisMatrix(
    const DynamicArm&, DerivativesData<DynamicArm>&, const Eigen::MatrixBase<Eigen::VectorXd>&,
    const Eigen::MatrixBase<Eigen::VectorXd>&) noexcept;
// Run-time sizes allocate by value, so these are not noexcept (ArmData is that path).
template DynamicArm::Vector generalizedGravity(const DynamicArm&,
                                               const Eigen::MatrixBase<Eigen::VectorXd>&);
template DynamicArm::Matrix inertia(const DynamicArm&, const Eigen::MatrixBase<Eigen::VectorXd>&);
template DynamicArm::Vector bias(const DynamicArm&, const Eigen::MatrixBase<Eigen::VectorXd>&,
                                 const Eigen::MatrixBase<Eigen::VectorXd>&);
}  // namespace flexlink

namespace {
using namespace flexlink;
/// Whether every by-value evaluation function is noexcept for ArmT: true for fixed sizes, false
/// for run-time sizes, which allocate (a bad_alloc must reach the caller, not terminate).
template <class T>
const T& value() noexcept;  // for unevaluated operands only (as std::declval)

template <class ArmT>
constexpr bool noexceptByValue(bool expected) {
  using V = typename ArmT::Vector;
  using U = typename ArmT::JointVector;
  const bool each[] = {noexcept(inertia(value<ArmT>(), value<V>())),
                       noexcept(bias(value<ArmT>(), value<V>(), value<V>())),
                       noexcept(coriolisMatrix(value<ArmT>(), value<V>(), value<V>())),
                       noexcept(forwardDynamics(value<ArmT>(), value<V>(), value<V>(), value<U>())),
                       noexcept(inverseDynamics(value<ArmT>(), value<V>(), value<V>(), value<V>())),
                       noexcept(generalizedGravity(value<ArmT>(), value<V>())),
                       noexcept(gravityStiffness(value<ArmT>(), value<V>())),
                       noexcept(gravitationalEnergy(value<ArmT>(), value<V>())),
                       noexcept(elasticAndDampingForces(value<ArmT>(), value<V>(), value<V>())),
                       noexcept(totalEnergy(value<ArmT>(), value<V>(), value<V>())),
                       noexcept(tipPosition(value<ArmT>(), value<V>())),
                       noexcept(jointPositions(value<ArmT>(), value<V>())),
                       noexcept(tipJacobian(value<ArmT>(), value<V>())),
                       noexcept(firstMoment(value<ArmT>(), value<V>()))};
  for (bool e : each) {
    if (e != expected) return false;
  }
  return true;
}
static_assert(noexceptByValue<Arm<2, 2>>(true));
static_assert(noexceptByValue<Arm<3, 1, 2, 3>>(true));
static_assert(noexceptByValue<DynamicArm>(false));
// the workspace overload is the noexcept path of run-time sizes
static_assert(noexcept(forwardDynamics(value<DynamicArm>(), std::declval<ArmData<DynamicArm>&>(),
                                       value<Eigen::VectorXd>(), value<Eigen::VectorXd>(),
                                       value<Eigen::VectorXd>())));
}  // namespace

TEST_CASE("templates instantiate under this language standard", "[build]") {
  CHECK(flexlink::Arm<3, 1, 2, 3>::Traits::coordinates == 9);
  CHECK(flexlink::ArmTraits<Eigen::Dynamic, Eigen::Dynamic>::coordinates == Eigen::Dynamic);
  CHECK(std::string(flexlink::kVersion) == FLEXLINK_PROJECT_VERSION);  // CMake's project()
}
