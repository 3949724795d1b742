// The deformed arm of recorded runs (`flexlink animate`, `simulate --animate`,
// flexlink.animate): a run's CSV read back, the links' shapes at its samples from the mode
// shapes (kinematics.hpp, pointPosition), and the self-contained HTML page that plays them.
#pragma once

#include <string>
#include <vector>

#include "flexlink/flexlink.hpp"
#include "flexlink/io/arm_file.hpp"

namespace flexlink::tools {

/// Bounds of an animation: its page stays a few megabytes whatever the runs' lengths.
struct AnimationLimits {
  static constexpr int maxRuns = 8;
  static constexpr std::size_t maxFrames = 2000;  ///< per run: longer runs are decimated in time
  static constexpr int minPoints = 2, maxPoints = 100, defaultPoints = 24;  ///< per link
  static constexpr std::size_t maxCsvBytes = std::size_t{1} << 31;          ///< 2 GiB
};

/// The samples of a run's CSV (`flexlink simulate`'s columns: t, then the coordinates named as
/// coordinateName; other columns ignored), at most AnimationLimits::maxFrames of them, evenly
/// spaced in the rows (first and last kept). Throws InputError "FILE:LINE:COL: ..." for a file
/// that is not such a CSV: a coordinate column missing, a cell that is not a finite number, a
/// time that does not increase.
struct RecordedRun {
  std::string path;
  std::vector<double> t;
  Eigen::MatrixXd q;     ///< one row per kept sample, columns the coordinates
  std::size_t rows = 0;  ///< data rows of the file
};
RecordedRun readRecordedRun(const std::string& path, const std::vector<std::string>& coordinates,
                            std::size_t maxFrames = AnimationLimits::maxFrames);
/// The same from samples in memory (rows of q at times t): InvalidParameter names the first
/// time that does not increase or the first value that is not finite.
RecordedRun recordedRun(const std::string& name, const Eigen::VectorXd& t, const Eigen::MatrixXd& q,
                        std::size_t maxFrames = AnimationLimits::maxFrames);

/// One run drawn: per frame the points along every link, base to tip, in the plane [m].
struct ArmFrames {
  std::string label, model;
  int links = 0, points = 0;  ///< points per link, both ends included
  std::vector<double> t;
  std::vector<double> xy;             ///< frame-major: (frame, link, point) -> x, y
  std::vector<double> tipDeflection;  ///< (frame, link): y_i(l_i) [m]
  Eigen::Vector2d point(std::size_t frame, int link, int k) const {
    const std::size_t at = 2 * ((frame * links + link) * points + k);
    return {xy[at], xy[at + 1]};
  }
};
/// The shapes of `run` on `arm` (its model: first order, nonlinear or geometrically exact);
/// `points` per link in [minPoints, maxPoints]. Throws InvalidParameter for a bad count and
/// NumericalFailure if a shape is not finite.
ArmFrames armFrames(const DynamicArm& arm, const RecordedRun& run, const std::string& label,
                    int points = AnimationLimits::defaultPoints);

/// The self-contained HTML page (no network, no external script) that plays `runs` overlaid:
/// a time slider, play / pause and speed, a legend, the time and each run's tip deflections.
/// `#t=SECONDS` in its address shows that time, paused. Labels and the title are escaped.
std::string animationPage(const std::vector<ArmFrames>& runs, const std::string& title);

/// The frame of `run` shown at time t: the last sample at or before t (the first before it).
std::size_t frameAt(const ArmFrames& run, double t) noexcept;

}  // namespace flexlink::tools
