// The command line of the flexlink CLI: arguments, options and the help texts.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "flexlink/io/arm_file.hpp"

namespace flexlink::tools {

struct Arguments {
  std::string command, file, second;
  std::vector<std::string> more;    // animate: the runs (and arm files) after ARM.yaml
  std::vector<Override> overrides;  // --set KEY=VALUE, in order
  std::map<std::string, std::string> options;
  bool help = false;
};

/// Checks the command, its options (each at most once, --set repeatable) and its files.
Arguments parseArguments(int argc, char** argv);
/// The usage of all commands, and the --help text of one.
const char* usageText();
const char* helpText(const std::string& command);

/// A positive finite number given as option `name`, or `fallback` if it is absent.
double numberOption(const Arguments& a, const std::string& name, double fallback);
/// numberOption within [low, high], the same limits as the arm file's key.
double rangedOption(const Arguments& a, const std::string& name, double fallback, double low,
                    double high);
std::string option(const Arguments& a, const std::string& name, const std::string& fallback = "");
/// `separator`-separated finite numbers; an item among the first `angles` (-1: any) ending in
/// "deg" is in degrees (returned in radians; for rates, deg/s in rad/s), elsewhere refused.
Eigen::VectorXd vectorOption(const Arguments& a, const std::string& name, int size,
                             char separator = ',', int angles = 0);

}  // namespace flexlink::tools
