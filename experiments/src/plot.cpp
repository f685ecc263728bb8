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
        curves.setdefault(row["basis"], []).append((int(row["coefficients"]), float(row[ycol])))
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
fig.savefig(png_path)
)PY";

// Single-quoted for the shell.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

bool plot_curves(const std::string& csv_path, const std::string& png_path, const PlotSpec& spec,
                 std::string* error) {
  const std::string command = std::string(kPython) + " - " + quoted(csv_path) + " " +
                              quoted(png_path) + " " + quoted(spec.title) + " " +
                              quoted(spec.y_column) + " " + quoted(spec.y_label) +
                              " >/dev/null 2>&1";
  FILE* pipe = popen(command.c_str(), "w");
  if (pipe == nullptr) {
    if (error != nullptr) *error = "cannot start " + std::string(kPython);
    return false;
  }
  std::fputs(kScript, pipe);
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

}  // namespace spherelet::experiments
