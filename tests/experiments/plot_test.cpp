#include "spherelet/experiments/plot.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

namespace spherelet::experiments {
namespace {

std::filesystem::path temp_dir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "spherelet-plot-XXXXXX").string();
  return mkdtemp(pattern.data());
}

TEST(PlotCurves, WritesAPng) {
  const auto dir = temp_dir();
  const auto csv = dir / "c.csv", png = dir / "c.png";
  std::ofstream(csv) << "basis,threshold_exponent,coefficients,relative_l1\n"
                        "linear,0,12,0.2\nlinear,1,100,0.05\nlifted-linear,0,12,0.1\n"
                        "lifted-linear,1,80,0.02\n";
  std::string error;
  ASSERT_TRUE(plot_curves(csv, png, {"test"}, &error)) << error;
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::filesystem::remove_all(dir);
}

TEST(PlotCurves, ReportsAFailureInsteadOfPrintingATraceback) {
  const auto dir = temp_dir();
  std::string error;
  EXPECT_FALSE(
      plot_curves((dir / "missing.csv").string(), (dir / "x.png").string(), {"t"}, &error));
  EXPECT_NE(error.find("x.png"), std::string::npos) << error;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
  std::filesystem::remove_all(dir);
}

TEST(PlotHemisphere, WritesAPngOfAPolarGrid) {
  const auto dir = temp_dir();
  const auto raw = dir / "h.f32", png = dir / "h.png";
  std::vector<float> values(4 * 16);
  for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(i % 16) / 16;
  std::ofstream(raw, std::ios::binary)
      .write(reinterpret_cast<const char*>(values.data()),
             static_cast<std::streamsize>(values.size() * sizeof(float)));
  std::string error;
  ASSERT_TRUE(plot_hemisphere(raw, 4, 16, png, "test", 0, &error)) << error;
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace spherelet::experiments
