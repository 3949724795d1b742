// The fixed-size arm types behind LoadedArm, instantiated once here (one per size with a
// generated kernel: the CLI, the sweeps and the Python module share them).
#include "loaded_arm.hpp"

#include <tuple>

namespace flexlink::tools::runner {
namespace {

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

template <int Links, int Modes>
std::unique_ptr<FixedPath> make(const ArmParameters& p) {
  if (static_cast<int>(p.links.size()) != Links) return nullptr;
  for (const auto& l : p.links)
    if (l.modes != Modes) return nullptr;
  return std::make_unique<FixedArmPath<Links, Modes>>(p);
}

template <int Links, int... Modes>
std::unique_ptr<FixedPath> makeAny(const ArmParameters& p, std::integer_sequence<int, Modes...>) {
  std::unique_ptr<FixedPath> path;
  ((path = path ? std::move(path) : make<Links, Modes + 1>(p)), ...);
  return path;
}

}  // namespace

std::unique_ptr<FixedPath> makeFixedPath(const ArmParameters& p) {
  if (p.links.size() == 1) return makeAny<1>(p, std::make_integer_sequence<int, 5>());
  if (p.links.size() == 2) return makeAny<2>(p, std::make_integer_sequence<int, 5>());
  if (p.links.size() == 3) return makeAny<3>(p, std::make_integer_sequence<int, 3>());
  return nullptr;
}

}  // namespace flexlink::tools::runner
