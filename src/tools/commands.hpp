// The commands of the flexlink CLI, one source file each; each returns the exit code and throws
// InputError for bad usage or input (exit 2).
#pragma once

#include "command_line.hpp"

namespace flexlink::tools {

/// flexlink modes: the clamped-mass modes of every link, or arm-level modes (modes_command.cpp).
int modesCommand(const Arguments& a);
/// flexlink simulate: a scenario of the arm file to CSV or JSON (simulate_command.cpp).
int simulateCommand(const Arguments& a);
/// flexlink eval: B, h, K, D, tip and energy at one state (eval_command.cpp).
int evalCommand(const Arguments& a);
/// flexlink sweep: every case of a sweep file, one CSV row each (sweep_command.cpp).
int sweepCommand(const Arguments& a);
/// flexlink animate: recorded runs as an HTML page or a still strip (animate_command.cpp).
int animateCommand(const Arguments& a);
/// flexlink fmu: the arm as an FMI 2.0 FMU (fmu_command.cpp).
int fmuCommand(const Arguments& a);

}  // namespace flexlink::tools
