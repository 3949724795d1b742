// The fixed-size arm types behind LoadedArm (loaded_arm.cpp): one FixedPath per size, compiled
// in fixed_arms_examples.cpp and fixed_arms_<links>.cpp so that the sizes build in parallel.
#pragma once

#include <memory>
#include <utility>

#include "loaded_arm.hpp"

namespace flexlink::tools::runner {

/// The hot paths of LoadedArm on Arm<Links, Modes> (the same modes on every link).
template <int Links, int Modes>
class FixedArmPath final : public FixedPath {
 public:
  explicit FixedArmPath(const ArmParameters& p) : arm_(p) {}
  std::string name() const override {
    return "Arm<" + std::to_string(Links) + ", " + std::to_string(Modes) + ">";
  }
  void forwardDynamicsRows(const RowsIn& Q, const RowsIn& V, const RowsIn& U,
                           RowsOut out) const noexcept override {
    runner::forwardDynamicsRows(arm_, Q, V, U, out);
  }
  void biasRows(const RowsIn& Q, const RowsIn& V, RowsOut out) const noexcept override {
    runner::biasRows(arm_, Q, V, out);
  }
  void run(const Scenario& s, const RunRequest& r, SampleSink& out) const override {
    runScenario(arm_, s, r, out);
  }

 private:
  Arm<Links, Modes> arm_;
};

/// The path for `p` if it has Links links of Modes modes each, else null.
template <int Links, int Modes>
std::unique_ptr<FixedPath> make(const ArmParameters& p) {
  if (static_cast<int>(p.links.size()) != Links) return nullptr;
  for (const auto& l : p.links)
    if (l.modes != Modes) return nullptr;
  return std::make_unique<FixedArmPath<Links, Modes>>(p);
}

/// The path for `p` if it has Links links of one of the mode counts Modes..., else null.
template <int Links, int... Modes>
std::unique_ptr<FixedPath> makeAny(const ArmParameters& p) {
  std::unique_ptr<FixedPath> path;
  ((path = path ? std::move(path) : make<Links, Modes>(p)), ...);
  return path;
}

/// The 13 sizes with a generated kernel (1 x 1..5, 2 x 1..5, 3 x 1..3), in two groups that the
/// test build compiles at different optimisation levels (src/tools/CMakeLists.txt):
/// fixed_arms_examples.cpp: the shipped examples' sizes, Arm<1, 3>, <1, 4>, <2, 2>, <2, 4>, <3, 3>;
std::unique_ptr<FixedPath> makeExampleSizePath(const ArmParameters& p);
/// fixed_arms_<links>.cpp: the others of that link count.
std::unique_ptr<FixedPath> makeFixedPath1(const ArmParameters& p);
std::unique_ptr<FixedPath> makeFixedPath2(const ArmParameters& p);
std::unique_ptr<FixedPath> makeFixedPath3(const ArmParameters& p);

}  // namespace flexlink::tools::runner
