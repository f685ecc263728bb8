// `spherelet experiment` (cli/experiment.cpp) run as a command: its options reach the experiments.
// SPHERELET_CLI is the path of the built `spherelet` (tests/CMakeLists.txt).

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::filesystem::path temp_dir() {
  std::string pattern =
      (std::filesystem::temp_directory_path() / "spherelet-experiment-XXXXXX").string();
  return mkdtemp(pattern.data());
}

// Runs `spherelet experiment ARGS --out DIR` and returns DIR/NAME.csv's rows by basis, each row
// without its basis (threshold_exponent, coefficients, the errors) as the CSV has it.
std::map<std::string, std::vector<std::string>> run(const std::string& args,
                                                    const std::string& name) {
  const auto dir = temp_dir();
  const std::string command = std::string(SPHERELET_CLI) + " experiment " + args + " --out '" +
                              dir.string() + "' > '" + (dir / "log").string() + "' 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream log(dir / "log");
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_EQ(status, 0) << command << "\n" << text.str();
  std::map<std::string, std::vector<std::string>> rows;
  std::ifstream csv(dir / (name + ".csv"));
  std::string line;
  std::getline(csv, line);  // header
  while (std::getline(csv, line)) {
    const size_t comma = line.find(',');
    rows[line.substr(0, comma)].push_back(line.substr(comma + 1));
  }
  std::filesystem::remove_all(dir);
  return rows;
}

// The coefficients column of each row.
std::vector<std::string> counts(const std::vector<std::string>& rows) {
  std::vector<std::string> out;
  for (const std::string& r : rows) {
    const size_t a = r.find(',') + 1;
    out.push_back(r.substr(a, r.find(',', a) - a));
  }
  return out;
}

// --lifting reaches the transform: on a tiny BRDF run, lifted Quadratic keeps other counts with
// the local rule, while Quadratic and lifted Bio-Haar (no I_{j,k} in their filters) give the
// same rows to the last digit.
TEST(ExperimentCommand, LiftingReachesTheLiftedVertexBasesOnly) {
  const std::string args = "brdf --level 3 --bases quadratic,lifted-quadratic,lifted-bio-haar";
  const auto finest = run(args + " --lifting finest", "brdf");
  const auto local = run(args + " --lifting local", "brdf");
  ASSERT_EQ(finest.size(), 3u);
  ASSERT_EQ(local.size(), 3u);
  EXPECT_NE(counts(finest.at("lifted-quadratic")), counts(local.at("lifted-quadratic")));
  EXPECT_EQ(finest.at("quadratic"), local.at("quadratic"));
  EXPECT_EQ(finest.at("lifted-bio-haar"), local.at("lifted-bio-haar"));
}

// --samples reaches the expansion: sampled at the expansion's level rather than one below, lifted
// Linear keeps other counts (the update step no longer moves lambda_E), Linear the same rows.
// The defaults are --samples error-level and --lifting finest: the plain run is neither of the
// others, and --lifting local moves lifted Linear's errors (its counts may stay).
TEST(ExperimentCommand, SamplesChangeTheLiftedBasisAndNotLinear) {
  const auto plain = run("sqrt-abs --level 3", "sqrt-abs");
  const auto paper = run("sqrt-abs --level 3 --samples expansion-level", "sqrt-abs");
  const auto local = run("sqrt-abs --level 3 --lifting local", "sqrt-abs");
  ASSERT_EQ(plain.size(), 2u);
  ASSERT_EQ(paper.size(), 2u);
  ASSERT_EQ(local.size(), 2u);
  EXPECT_NE(counts(plain.at("lifted-linear")), counts(paper.at("lifted-linear")));
  EXPECT_NE(plain.at("lifted-linear"), local.at("lifted-linear"));
  EXPECT_EQ(plain.at("linear"), paper.at("linear"));
  EXPECT_EQ(plain.at("linear"), local.at("linear"));
}

TEST(ExperimentCommand, RefusesAnUnknownLiftingRule) {
  const auto dir = temp_dir();
  const std::string command = std::string(SPHERELET_CLI) +
                              " experiment sqrt-abs --level 2 --lifting paper --out '" +
                              dir.string() + "' > /dev/null 2>&1";
  EXPECT_NE(std::system(command.c_str()), 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "sqrt-abs.csv"));
  std::filesystem::remove_all(dir);
}

}  // namespace
