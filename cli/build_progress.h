#pragma once

// BuildProgress: what `spherelet build` says while it works (docs/design.md, "Commands": "long work
// shows progress with a percentage, on a terminal and in logs"): the stage it is in, the share of
// the build done and an estimate of the time left, rewritten in place on a terminal and one line
// per stage (and every 5 % within the refinement) when stderr is piped; with --timings each stage's
// wall and CPU seconds at the end.
//
// The share done comes from the stages' measured costs in the served earth's build (ETOPO5 to
// level 10, refined to 50 m: docs/benchmarks.md, "Refined to a tolerance"), the stages that a
// build without --tolerance skips left out: an estimate, stage by stage, not a measurement.

#include <chrono>
#include <string>
#include <string_view>
#include <vector>

namespace spherelet::cli {

// The share of a build done when the stage `stage` begins, in [0, 1), from the measured costs of
// the stages before it (`refined`: the build refines below its base level). Stages not in the
// table count as free.
double build_share_before(std::string_view stage, bool refined);
// The same when it ends: the share before it plus its own.
double build_share_after(std::string_view stage, bool refined);

// The seconds left when a share `done` of the work took `elapsed` seconds: elapsed (1 - done) /
// done, or a negative number (unknown) while nothing is done.
double seconds_left(double elapsed, double done);

class BuildProgress {
 public:
  // `command`: the subcommand named on each line (build, merge).
  BuildProgress(bool refined, bool timings, std::string command = "build");
  // A stage begins (the command's own stages).
  void operator()(const char* stage) { (*this)(stage, 0); }
  // build_forest's progress (BuildProgressFn): a stage begins (share 0), or a share of the stage
  // it is in is done; said again when the whole's percentage moved by 1 (on a terminal) or 5
  // (piped).
  void operator()(const char* stage, double share);
  double elapsed() const;
  // The build is done: clears the terminal's line (piped: says 100 %), prints the timings if
  // asked.
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  void say(const std::string& stage, double done);
  static double cpu_seconds();
  bool refined_, terminal_, timings_;
  std::string command_;
  Clock::time_point start_, last_;
  double last_cpu_ = 0;
  double said_ = 0;  // the share last said
  std::vector<std::string> names_;
  std::vector<double> seconds_, cpu_;
};

}  // namespace spherelet::cli
