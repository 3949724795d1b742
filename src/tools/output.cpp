#include "output.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "arm_file.hpp"

namespace flexlink::tools {
namespace {

std::string temporaryBeside(const std::string& path) {
  std::random_device device;
  return path + ".tmp" + std::to_string(device() % 1000000);
}

std::string extensionOf(const std::string& path) {
  return std::filesystem::path(path).extension().string();
}

}  // namespace

void writeAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string temporary = temporaryBeside(path);
  try {
    {
      std::ofstream out(temporary);
      if (!out) throw Error("cannot write " + path);
      write(out);
      out.flush();
      if (!out) throw Error("writing " + path + " failed");
    }
    std::filesystem::rename(temporary, path);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
}

void plotPanels(const std::string& csv, const std::vector<Panel>& panels, const std::string& title,
                const std::string& output, int columns) {
  const std::string ext = extensionOf(output);
  std::string terminal;
  const int rows = static_cast<int>((panels.size() + columns - 1) / columns);
  if (ext == ".png") {
    terminal = "pngcairo size " + std::to_string(560 * columns) + "," +
               std::to_string(380 * rows + 40) + " font 'sans,10'";
  } else if (ext == ".svg") {
    terminal = "svg size " + std::to_string(560 * columns) + "," + std::to_string(380 * rows + 40) +
               " dynamic font 'sans,10'";
  } else {
    throw InputError(output + ": plot files must end in .png or .svg");
  }
  const std::string temporary = temporaryBeside(output) + ext;
  const std::string script = temporaryBeside(output) + ".gp";
  {
    std::ofstream gp(script);
    gp << "set terminal " << terminal << "\n";
    gp << "set output '" << temporary << "'\n";
    gp << "set termoption noenhanced\n";
    gp << "set datafile separator ','\n";
    gp << "set key top right box opaque\nset grid\n";
    gp << "set multiplot layout " << rows << "," << columns << " title '" << title << "'\n";
    for (const Panel& p : panels) {
      gp << "set title '" << p.title << "'\nset xlabel '" << p.xlabel << "'\nset ylabel '"
         << p.ylabel << "'\n";
      gp << (p.equalAxes ? "set size ratio -1\n" : "set size noratio\n");
      gp << "plot ";
      for (std::size_t k = 0; k < p.yColumns.size(); ++k) {
        gp << (k ? ", " : "") << "'" << csv << "' every ::1 using " << p.xColumn << ":"
           << p.yColumns[k] << " with lines lw 1.5 title '" << p.labels[k] << "'";
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
  }
  const std::string command = "gnuplot '" + script + "' 2>&1";
  std::string messages;
  int status = -1;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[256];
    while (fgets(buffer, sizeof buffer, pipe)) messages += buffer;
    status = pclose(pipe);
  }
  std::error_code ignored;
  std::filesystem::remove(script, ignored);
  if (status != 0 || !std::filesystem::exists(temporary)) {
    std::filesystem::remove(temporary, ignored);
    throw Error("gnuplot failed to draw " + output +
                " (is gnuplot installed? Debian: gnuplot-nox): " + messages);
  }
  std::filesystem::rename(temporary, output);
}

}  // namespace flexlink::tools
