#pragma once

// PNG plots of compression curves, drawn by matplotlib (Debian's python3-matplotlib, which loads
// under /usr/bin/python3): coefficients against relative error on log-log axes with a legend, as
// the paper's Figures 10 and 11.

#include <string>

namespace spherelet::experiments {

struct PlotSpec {
  std::string title;
  std::string y_column = "relative_l1";  // any error column of curves_csv
  std::string y_label = "relative l1 error";
};

// Reads `csv_path` (curves_csv format; one curve per basis, or per value of a `curve` column when
// there is one), writes `png_path`. False with the reason in *error when
// the interpreter or matplotlib is missing or the plot fails.
bool plot_curves(const std::string& csv_path, const std::string& png_path, const PlotSpec& spec,
                 std::string* error);

// A pseudo-coloured map (Figure 12): `raw_path` holds height x width float32 values in metres,
// rows from north to south on an equirectangular grid; blues below sea level, greens to browns
// and white above.
bool plot_map(const std::string& raw_path, int width, int height, const std::string& png_path,
              const std::string& title, std::string* error);

// A function over the hemisphere (Figure 13): `raw_path` holds rows x cols float32 values on a
// polar grid, rows from the pole to the horizon (zenith angle 90 / rows * (row + 0.5) degrees),
// columns at longitudes -180 + 360 / cols * (col + 0.5). Drawn as the graph of the function over
// the unit disk x = sin(theta) cos(phi), y = sin(theta) sin(phi), in 3D and seen from above, with
// heights from 0 (or the data's minimum, if negative) to `z_max` (or the data's maximum, if
// larger), so that pictures drawn with the same z_max compare.
bool plot_hemisphere(const std::string& raw_path, int rows, int cols, const std::string& png_path,
                     const std::string& title, double z_max, std::string* error);

}  // namespace spherelet::experiments
