#pragma once

// What the command tests share: a program run through the shell with its standard output and
// error captured in files of a folder, and its exit status.

#include <stdlib.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace spherelet::testing {

struct Outcome {
  int status = -1;  // the exit status; -1 when killed by a signal
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `program args` (a shell command line: quote paths) with stdout and stderr in dir/out and
// dir/err.
inline Outcome run_program(const std::string& program, const std::string& args,
                           const std::filesystem::path& dir) {
  const std::string command = program + " " + args + " > '" + (dir / "out").string() + "' 2> '" +
                              (dir / "err").string() + "'";
  const int raw = std::system(command.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(dir / "out"), slurp(dir / "err")};
}

// The built `spherelet` (SPHERELET_CLI, tests/CMakeLists.txt).
inline Outcome run(const std::string& args, const std::filesystem::path& dir) {
  return run_program(SPHERELET_CLI, args, dir);
}

}  // namespace spherelet::testing
