// SPDX-License-Identifier: MIT
// Runs the kiip tool (KIIP_CLI_PATH, from examples/kiip/CMakeLists.txt) for the command-line
// tests: in a working folder of its own under the test binary folder, emptied once per
// process, with stdout and stderr captured to files so stdout is not a terminal.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace kiip::test {

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// One line of a CSV the tool wrote, split at its commas, empty cells included.
inline std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

struct CliRun {
  int code = -1;  ///< exit code, -1 when the tool did not exit normally (a crash)
  std::string out, err;
};

class KiipCli {
 public:
  /// The working folder is <test binary folder>/<folder_name>.
  explicit KiipCli(const std::string& folder_name)
      : folder_(std::filesystem::path(KIIP_TEST_BINARY_DIR) / folder_name) {
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }

  [[nodiscard]] const std::filesystem::path& folder() const noexcept { return folder_; }
  [[nodiscard]] std::string at(const std::string& name) const { return (folder_ / name).string(); }

  /// `kiip <args>` run from the working folder, stdin empty.
  CliRun run(const std::string& args) {
    const std::string out = at("run" + std::to_string(runs_) + ".out");
    const std::string err = at("run" + std::to_string(runs_) + ".err");
    ++runs_;
    const std::string command = "cd '" + folder_.string() + "' && '" KIIP_CLI_PATH "' " + args +
                                " >'" + out + "' 2>'" + err + "' </dev/null";
    const int status = std::system(command.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

 private:
  std::filesystem::path folder_;
  int runs_ = 0;
};

}  // namespace kiip::test
