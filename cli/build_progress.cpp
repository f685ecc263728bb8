#include "build_progress.h"

#include <sys/resource.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <utility>

#include "spherelet/store/forest_builder.h"

namespace spherelet::cli {
namespace {

struct StageCost {
  std::string_view name;
  double seconds;   // wall seconds in the served earth's build (docs/benchmarks.md)
  bool refinement;  // only when the build refines below its base level
};

// In the order build_forest runs them (forest_builder.h's build_stage), with the command's own.
constexpr std::array<StageCost, 13> kStages = {{
    {"reading the raster", 0.5, false},
    {build_stage::kSubdividing, 1.6, false},
    {build_stage::kSampling, 1.1, false},
    {build_stage::kAnalysing, 10.0, false},
    {build_stage::kCuttingPatches, 0.7, false},
    {build_stage::kBounding, 7.1, false},
    {build_stage::kSynthesising, 0.5, false},
    {build_stage::kMeasuring, 4.2, false},
    {build_stage::kRefining, 37.1, true},
    {build_stage::kBoundingDeep, 1.0, true},
    {build_stage::kCuttingDeepPatches, 7.3, true},
    {"writing", 0.5, false},
    {"done", 0, false},
}};

}  // namespace

double build_share_before(std::string_view stage, bool refined) {
  double before = 0, total = 0;
  bool found = false;
  for (const StageCost& s : kStages) {
    if (s.refinement && !refined) continue;
    if (s.name == stage) found = true;
    if (!found) before += s.seconds;
    total += s.seconds;
  }
  return found ? before / total : 0;
}

double build_share_after(std::string_view stage, bool refined) {
  double upto = 0, total = 0;
  bool found = false;
  for (const StageCost& s : kStages) {
    if (s.refinement && !refined) continue;
    if (!found) upto += s.seconds;
    if (s.name == stage) found = true;
    total += s.seconds;
  }
  return found ? upto / total : 0;
}

double seconds_left(double elapsed, double done) {
  return done > 0 ? elapsed * (1 - done) / done : -1;
}

BuildProgress::BuildProgress(bool refined, bool timings, std::string command)
    : refined_(refined),
      terminal_(::isatty(STDERR_FILENO) != 0),
      timings_(timings),
      command_(std::move(command)),
      start_(Clock::now()),
      last_(start_) {}

void BuildProgress::operator()(const char* stage, double share) {
  if (share > 0 && !names_.empty() && names_.back() == stage) {
    const double before = build_share_before(stage, refined_);
    const double done = before + share * (build_share_after(stage, refined_) - before);
    if (100 * (done - said_) >= (terminal_ ? 1 : 5)) say(stage, done);
    return;
  }
  const auto now = Clock::now();
  const double cpu = cpu_seconds();
  if (!names_.empty()) {
    seconds_.push_back(std::chrono::duration<double>(now - last_).count());
    cpu_.push_back(cpu - last_cpu_);
  }
  names_.emplace_back(stage);
  last_ = now;
  last_cpu_ = cpu;
  say(stage, build_share_before(stage, refined_));
}

void BuildProgress::say(const std::string& stage, double done) {
  said_ = done;
  const double s = elapsed(), left = seconds_left(s, done);
  char eta[48] = "";
  if (left >= 0) std::snprintf(eta, sizeof eta, ", about %.0f s left", left);
  if (terminal_) {
    std::fprintf(stderr, "\r\033[K[%6.1f s] %3.0f %% %s...%s", s, 100 * done, stage.c_str(), eta);
  } else {
    std::fprintf(stderr, "spherelet %s: %3.0f %% %s (%.1f s%s)\n", command_.c_str(), 100 * done,
                 stage.c_str(), s, eta);
  }
  std::fflush(stderr);
}

double BuildProgress::elapsed() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

void BuildProgress::finish() {
  if (!names_.empty()) {
    seconds_.push_back(std::chrono::duration<double>(Clock::now() - last_).count());
    cpu_.push_back(cpu_seconds() - last_cpu_);
  }
  if (terminal_) {
    std::fprintf(stderr, "\r\033[K");
  } else {
    std::fprintf(stderr, "spherelet %s: 100 %% done (%.1f s)\n", command_.c_str(), elapsed());
  }
  if (!timings_) return;
  std::string line = "stages (wall s / cpu s of all threads):";
  char item[128];
  for (size_t i = 0; i < names_.size(); ++i) {
    std::snprintf(item, sizeof item, "%s %s %.2f / %.2f", i ? "," : "", names_[i].c_str(),
                  seconds_[i], cpu_[i]);
    line += item;
  }
  std::fprintf(stderr, "%s\n", line.c_str());
}

// User and system time of the whole process: on a loaded machine the wall time says more about
// the neighbours than about the stage.
double BuildProgress::cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return s(u.ru_utime) + s(u.ru_stime);
}

}  // namespace spherelet::cli
