#include "serve.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace spherelet::cli {
namespace {

std::string read_source(const std::string& path) {
  std::ifstream in(std::string(SPHERELET_SOURCE_DIR) + "/" + path);
  EXPECT_TRUE(in) << path;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The default forest is built in four places besides `serve`'s first run; a file of that name
// built with other flags would be taken for it. Each place names the file and passes the flags of
// kDefaultForestFlags, in that order.
TEST(DefaultForest, IsBuiltWithTheSameFlagsEverywhere) {
  std::string flags;
  for (const char* f : kDefaultForestFlags) flags += (flags.empty() ? "" : " ") + std::string(f);
  EXPECT_EQ(flags, "--band 2 --tolerance 50 --quantum 16");
  for (const char* path : {"docker/Dockerfile", "bench/run-all", "bench/run-wasm-vs-native.sh"}) {
    const std::string text = read_source(path);
    EXPECT_NE(text.find(kDefaultForestName), std::string::npos) << path;
    EXPECT_NE(text.find(flags), std::string::npos) << path << " does not build with " << flags;
  }
  const std::string http = read_source("docs/http.md");
  EXPECT_NE(http.find(kDefaultForestName), std::string::npos);
  EXPECT_NE(http.find(flags), std::string::npos) << "docs/http.md";
}

}  // namespace
}  // namespace spherelet::cli
