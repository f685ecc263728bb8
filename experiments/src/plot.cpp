#include "spherelet/experiments/plot.h"

#include <sys/wait.h>

#include <cstdio>
#include <memory>

namespace spherelet::experiments {
namespace {

constexpr const char* kPython = "/usr/bin/python3";

// The plotting script, fed to the interpreter on standard input; arguments follow "-".
constexpr const char* kScript = R"PY(
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
csv_path, png_path, title, ycol, ylabel = sys.argv[1:6]
curves = {}
with open(csv_path) as f:
    for row in csv.DictReader(f):
        key = row.get("curve") or row["basis"]
        curves.setdefault(key, []).append((int(row["coefficients"]), float(row[ycol])))
fig, ax = plt.subplots(figsize=(7, 5), dpi=120)
for basis, pts in curves.items():
    pts = [p for p in pts if p[1] > 0]
    ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", markersize=3, label=basis)
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("number of coefficients")
ax.set_ylabel(ylabel)
ax.set_title(title)
ax.grid(True, which="both", alpha=0.3)
ax.legend()
fig.tight_layout()
import os
partial = png_path + ".partial"
fig.savefig(partial, format="png")
os.replace(partial, png_path)
)PY";

// Single-quoted for the shell.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

constexpr const char* kMapScript = R"PY(
import sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.colors import LinearSegmentedColormap, TwoSlopeNorm
raw_path, width, height, png_path, title = sys.argv[1:6]
z = np.fromfile(raw_path, dtype=np.float32).reshape(int(height), int(width))
sea = ["#08306b", "#2171b5", "#6baed6", "#c6dbef"]
land = ["#1a9850", "#a6d96a", "#fee08b", "#d8b365", "#8c510a", "#ffffff"]
cmap = LinearSegmentedColormap.from_list("hypsometric", sea + land)
norm = TwoSlopeNorm(vmin=min(float(z.min()), -1.0), vcenter=0.0, vmax=max(float(z.max()), 1.0))
fig, ax = plt.subplots(figsize=(10, 5.4), dpi=120)
im = ax.imshow(z, extent=[-180, 180, -90, 90], cmap=cmap, norm=norm, interpolation="nearest")
ax.set_xlabel("longitude")
ax.set_ylabel("latitude")
ax.set_title(title)
fig.colorbar(im, ax=ax, shrink=0.8, label="metres")
fig.tight_layout()
import os
partial = png_path + ".partial"
fig.savefig(partial, format="png")
os.replace(partial, png_path)
)PY";

constexpr const char* kHemisphereScript = R"PY(
import sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
raw_path, rows, cols, png_path, title, z_max = sys.argv[1:7]
rows, cols = int(rows), int(cols)
z = np.fromfile(raw_path, dtype=np.float32).reshape(rows, cols).astype(float)
theta = (np.arange(rows) + 0.5) * (np.pi / 2) / rows
phi = -np.pi + (np.arange(cols) + 0.5) * 2 * np.pi / cols
z = np.concatenate([z, z[:, :1]], axis=1)  # close the surface across longitude 180
phi = np.append(phi, phi[0] + 2 * np.pi)
z = np.vstack([np.full((1, cols + 1), z[0].mean()), z])  # and over the pole
theta = np.concatenate([[0.0], theta])
t, p = np.meshgrid(theta, phi, indexing="ij")
x, y = np.sin(t) * np.cos(p), np.sin(t) * np.sin(p)
top = max(float(z_max), float(z.max()))
bottom = min(0.0, float(z.min()))
fig = plt.figure(figsize=(12, 5.6), dpi=120)
ax = fig.add_subplot(1, 2, 1, projection="3d")
ax.plot_surface(x, y, z, cmap="viridis", vmin=bottom, vmax=top, rcount=rows + 1, ccount=cols + 1,
                linewidth=0, antialiased=False)
ax.set_zlim(bottom, top)
ax.set_xlabel("x = sin(theta) cos(phi)")
ax.set_ylabel("y = sin(theta) sin(phi)")
ax.set_zlabel("value")
ax.view_init(elev=28, azim=-120)
top_view = fig.add_subplot(1, 2, 2)
mesh = top_view.pcolormesh(x, y, z, cmap="viridis", vmin=bottom, vmax=top, shading="gouraud")
top_view.set_aspect("equal")
top_view.set_xlabel("x = sin(theta) cos(phi)")
top_view.set_ylabel("y = sin(theta) sin(phi)")
top_view.set_title("seen from the normal")
fig.colorbar(mesh, ax=top_view, shrink=0.85, label="value")
fig.suptitle(title)
fig.subplots_adjust(left=0.02, right=0.97, bottom=0.1, top=0.9, wspace=0.15)
import os
partial = png_path + ".partial"
fig.savefig(partial, format="png")
os.replace(partial, png_path)
)PY";

bool run_script(const char* script, const std::string& args, const std::string& png_path,
                std::string* error) {
  const std::string command = std::string(kPython) + " - " + args + " >/dev/null 2>&1";
  FILE* pipe = popen(command.c_str(), "w");
  if (pipe == nullptr) {
    if (error != nullptr) *error = "cannot start " + std::string(kPython);
    return false;
  }
  std::fputs(script, pipe);
  const int status = pclose(pipe);
  if (status != 0) {
    if (error != nullptr) {
      *error = "plotting " + png_path + " failed (" + kPython +
               " with matplotlib, from Debian's python3-matplotlib, exited with status " +
               std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
    }
    return false;
  }
  return true;
}

}  // namespace

bool plot_curves(const std::string& csv_path, const std::string& png_path, const PlotSpec& spec,
                 std::string* error) {
  return run_script(kScript,
                    quoted(csv_path) + " " + quoted(png_path) + " " + quoted(spec.title) + " " +
                        quoted(spec.y_column) + " " + quoted(spec.y_label),
                    png_path, error);
}

bool plot_map(const std::string& raw_path, int width, int height, const std::string& png_path,
              const std::string& title, std::string* error) {
  return run_script(kMapScript,
                    quoted(raw_path) + " " + std::to_string(width) + " " + std::to_string(height) +
                        " " + quoted(png_path) + " " + quoted(title),
                    png_path, error);
}

bool plot_hemisphere(const std::string& raw_path, int rows, int cols, const std::string& png_path,
                     const std::string& title, double z_max, std::string* error) {
  return run_script(kHemisphereScript,
                    quoted(raw_path) + " " + std::to_string(rows) + " " + std::to_string(cols) +
                        " " + quoted(png_path) + " " + quoted(title) + " " + std::to_string(z_max),
                    png_path, error);
}

}  // namespace spherelet::experiments
