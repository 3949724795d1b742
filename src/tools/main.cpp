// flexlink: command-line simulator of planar flexible arms described in YAML.
//   flexlink modes ARM.yaml [--format table|json|csv] [--plot FILE] [--samples N]
//                 [--arm-at RAD,.. | --arm-sweep J:FROM:TO:COUNT]
//   flexlink simulate ARM.yaml [--scenario NAME] [-o OUT.csv] [--plot FILE]
//            [--integrator rk4|cvode] [--dt S] [--duration S] [--output-step S]
//            [--rtol R --atol A]
//   flexlink eval ARM.yaml --q V --qd V [--format json|table] [--scenario NAME]
//   flexlink sweep ARM.yaml SWEEP.yaml [-o RESULTS.csv] [--jobs K] [--shard I/N]
// Exit codes: 0 success, 2 bad usage or bad input file, 1 failure during a run.
// One source file per command (commands.hpp), the command line in command_line.cpp, output
// formatting in formatting.cpp and output.cpp.
#include <exception>
#include <iostream>
#include <new>

#include "commands.hpp"
#include "flexlink/version.hpp"
#include "output.hpp"

using namespace flexlink;
using namespace flexlink::tools;

int main(int argc, char** argv) {
  installInterruptHandlers();
  try {
    const Arguments a = parseArguments(argc, argv);
    if (a.command == "--help" || a.command == "-h") {
      std::cout << usageText();
      return 0;
    }
    if (a.command == "--version") {
      std::cout << "flexlink " << kVersion << "\n";
      return 0;
    }
    if (a.help) {
      std::cout << helpText(a.command);
      return 0;
    }
    if (a.command == "modes") return modesCommand(a);
    if (a.command == "simulate") return simulateCommand(a);
    if (a.command == "sweep") return sweepCommand(a);
    if (a.command == "animate") return animateCommand(a);
    if (a.command == "fmu") return fmuCommand(a);
    return evalCommand(a);
  } catch (const InputError& e) {
    std::cerr << "flexlink: error: " << e.what() << "\n";
    return 2;
  } catch (const Interrupted& e) {
    std::cerr << "flexlink: " << e.what() << "\n";
    return 128 + interruptSignal();
  } catch (const std::bad_alloc&) {
    std::cerr << "flexlink: failed: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "flexlink: failed: " << e.what() << "\n";
    return 1;
  }
}
