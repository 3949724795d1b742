/// \file
/// The six simulations of the paper's Sec. VII (Figs. 5-10) on the example arm with nominal
/// payload and two modes per link: initial state, damping and input of each.
#pragma once

#include <string>
#include <vector>

#include "flexlink/arm/parameters.hpp"
#include "flexlink/simulate/inputs.hpp"

namespace flexlink {

/// One of the paper's runs, for an arm with q = (theta1, theta2, d11, d12, d21, d22).
struct PaperRun {
  std::string name;                ///< "fig5" .. "fig10"
  Eigen::Matrix<double, 6, 1> q0;  ///< initial coordinates
  bool damped = false;             ///< D_i = 0.1 sqrt(K_i), i = 3..6
  bool bangBang = false;           ///< +-0.2 N m at both joints
  double switchTime = 0.5;         ///< not given in the paper (docs/errata.md): a parameter
  double stopTime = 1.0;

  Damping damping() const {
    return damped ? Damping{{}, Damping::Structural::SqrtStiffness, 0.1} : Damping{};
  }
  TorqueProfile<2> input() const {
    return bangBang ? TorqueProfile<2>::bangBang(Eigen::Vector2d(0.2, 0.2), switchTime, stopTime)
                    : TorqueProfile<2>::constant(Eigen::Vector2d::Zero());
  }
};

/// Figs. 5-10 of the paper, 2 s each, RK4 at 1 ms in the paper.
inline std::vector<PaperRun> paperRuns() {
  using V = Eigen::Matrix<double, 6, 1>;
  const V extended = (V() << 0, 0, 0, 0, 0.1, 0.002).finished();           // Figs. 5, 7
  const V rightAngle = (V() << 0, M_PI / 2, 0.1, 0.002, 0, 0).finished();  // Figs. 6, 8
  return {{"fig5", extended, false, false}, {"fig6", rightAngle, false, false},
          {"fig7", extended, true, false},  {"fig8", rightAngle, true, false},
          {"fig9", V::Zero(), false, true}, {"fig10", V::Zero(), true, true}};
}

}  // namespace flexlink
