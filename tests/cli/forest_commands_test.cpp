// `spherelet build`, `info` (cli/forest_commands.cpp) run as commands. SPHERELET_CLI is the path of
// the built `spherelet` (tests/CMakeLists.txt).
#include "forest_commands.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "command.h"

namespace {

namespace fs = std::filesystem;

constexpr const char* kEtopo60 = "/usr/share/ferret-vis/data/etopo60.cdf";

using spherelet::testing::Outcome;
using spherelet::testing::run;

fs::path temp_dir() {
  std::string pattern = (fs::temp_directory_path() / "spherelet-build-XXXXXX").string();
  return mkdtemp(pattern.data());
}

// A tolerance or max level that cannot be built: one line on stderr naming the option, exit 2,
// and no file (nor a temporary) left in the output's folder, an old forest there untouched.
TEST(BuildCommand, RefusesABadToleranceOrMaxLevelWithOneLineAndWritesNothing) {
  const fs::path dir = temp_dir();
  const fs::path out = dir / "f.forest";
  {
    std::ofstream old(out);
    old << "an older file";
  }
  const char* bad[] = {"--tolerance -1",
                       "--tolerance nan",
                       "--tolerance inf",
                       "--tolerance 0.5",
                       "--tolerance 2 --quantum 4",
                       "--tolerance x",
                       "--tolerance 5 --max-level 7",
                       "--tolerance 5 --max-level 6",
                       "--tolerance 5 --max-level 30",
                       "--tolerance 5 --max-level 12.5",
                       "--max-level 12"};
  for (const char* args : bad) {
    const Outcome r = run(std::string("build --input ") + kEtopo60 + " --level 7 --output '" +
                              out.string() + "' " + args,
                          dir);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    const bool names = r.err.find("--tolerance") != std::string::npos ||
                       r.err.find("--max-level") != std::string::npos;
    EXPECT_TRUE(names) << args << ": " << r.err;
    size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 3u) << args;  // the old forest, out and err
    std::ifstream old(out);
    std::string text;
    std::getline(old, text);
    EXPECT_EQ(text, "an older file") << args;
  }
  fs::remove_all(dir);
}

// Piped, the build says each stage with the share done and the time left, rising to 100 %.
TEST(BuildCommand, ProgressIsOneLinePerStageWithAPercentageWhenPiped) {
  const fs::path dir = temp_dir();
  const Outcome b = run(std::string("build --input ") + kEtopo60 + " --level 6 --output '" +
                            (dir / "f.forest").string() + "' --tolerance 200 --max-level 9",
                        dir);
  ASSERT_EQ(b.status, 0) << b.err;
  std::stringstream in(b.err);
  double last = -1;
  int lines = 0;
  for (std::string line; std::getline(in, line);) {
    ASSERT_EQ(line.rfind("spherelet build: ", 0), 0u) << line;
    const double percent = std::stod(line.substr(17));
    EXPECT_GE(percent, last) << line;
    last = percent;
    ++lines;
    if (percent > 0 && percent < 100) {
      EXPECT_NE(line.find("s left)"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(last, 100);
  EXPECT_NE(b.err.find("refining below the base level"), std::string::npos) << b.err;
  EXPECT_GE(lines, 10);
  fs::remove_all(dir);
}

// A good tolerance builds a forest deeper than its base whose info says so.
TEST(BuildCommand, ToleranceBuildsDeepLevelsThatInfoReports) {
  const fs::path dir = temp_dir();
  const fs::path out = dir / "f.forest";
  const Outcome b = run(std::string("build --input ") + kEtopo60 + " --level 6 --output '" +
                            out.string() + "' --tolerance 100 --max-level 14",
                        dir);
  ASSERT_EQ(b.status, 0) << b.err;
  const Outcome i = run("info '" + out.string() + "'", dir);
  ASSERT_EQ(i.status, 0) << i.err;
  const auto j = nlohmann::json::parse(i.out);
  EXPECT_EQ(j["version"], 5);
  EXPECT_GT(j["deep_level"].get<int>(), 6);
  EXPECT_LE(j["deep_level"].get<int>(), 14);
  EXPECT_GT(j["deep_patches"].get<int>(), 0);
  EXPECT_LE(j["tolerance"].get<double>(), 100.0);
  EXPECT_GT(j["base_tolerance"].get<double>(), 100.0);
  EXPECT_LE(j["representation_error"]["max"].get<double>(), 100.0);
  // query --deep lists the deep patches after the base's; without it none below the base level.
  auto query = [&](const std::string& flag) {
    const Outcome q =
        run("query '" + out.string() + "' --bbox=80,25,95,35 --max-error 100" + flag, dir);
    EXPECT_EQ(q.status, 0) << q.err;
    size_t deep = 0, lines = 0;
    bool after_deep = false;
    std::stringstream in(q.out);
    for (std::string line; std::getline(in, line); ++lines) {
      const auto p = nlohmann::json::parse(line);
      const bool is_deep = p.value("deep", false);
      EXPECT_TRUE(is_deep || !after_deep) << "a base patch after a deep one: " << line;
      after_deep = after_deep || is_deep;
      if (is_deep) {
        ++deep;
        EXPECT_GT(p["bytes"].get<int>(), 0);
        EXPECT_LE(p["bound"].get<double>(), j["base_tolerance"].get<double>());
      }
    }
    EXPECT_GT(lines, 0u);
    return deep;
  };
  EXPECT_GT(query(" --deep"), 0u);
  EXPECT_EQ(query(""), 0u);
  fs::remove_all(dir);
}

}  // namespace
