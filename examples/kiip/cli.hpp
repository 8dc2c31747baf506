// SPDX-License-Identifier: MIT
// Shared pieces of the kiip command-line tool: option parsing with usage errors (exit 2),
// strict number parsing, the progress bar, reading an input marker file with its axes, and
// the joints CSV. The commands live in info.cpp, synth.cpp, solve.cpp (and demo.cpp).
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <kiip/core/types.hpp>
#include <kiip/io/c3d.hpp>
#include <kiip/io/frames.hpp>
#include <kiip/io/trajectories.hpp>
#include <kiip/io/trc.hpp>
#include <kiip/topology/presets.hpp>
#include <kiip/topology/runtime.hpp>
#include <kiip/topology/traits.hpp>

namespace kiip::cli {

using Topology = FullBody;
using Traits = TopologyTraits<Topology>;
inline constexpr std::string_view topologyName = "FullBody";
/// The skeleton of a marker set with joint lines: room for 32 limbs, 256 markers, 8 on a
/// limb (docs/topology.md). Its calibration files say `topology runtime`.
using RuntimeSkeleton = RuntimeTopology<32, 256, 8>;
inline constexpr std::string_view runtimeTopologyName = "runtime";

/// Bad usage: main prints "kiip <command>: <message>" and a hint to --help, exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// --help was asked for: main prints the command's help and exits 0.
struct HelpRequested {};

/// One option of a command: `--name VALUE` (or `--name=VALUE`), or a flag.
struct Option {
  std::string_view name;  ///< without the dashes
  bool takesValue = true;
  std::optional<std::string> value{};
  bool given = false;
};

/// Parses argv[first...] against `options`: positional arguments are returned, options
/// filled in. -h / --help anywhere throws HelpRequested; an unknown option, a missing value
/// or a repeated option throws UsageError.
inline std::vector<std::string> parseArguments(int argc, char** argv, int first,
                                               std::vector<Option>& options) {
  std::vector<std::string> positional;
  bool only_positional = false;
  for (int i = first; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (!only_positional && (arg == "-h" || arg == "--help")) throw HelpRequested{};
  }
  for (int i = first; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (only_positional || arg.size() < 2 || arg[0] != '-' ||
        (arg[1] != '-' && !(arg[1] >= 'a' && arg[1] <= 'z'))) {
      positional.emplace_back(arg);
      continue;
    }
    if (arg == "--") {
      only_positional = true;
      continue;
    }
    if (arg[1] != '-') throw UsageError("unknown option '" + std::string(arg) + "'");
    arg.remove_prefix(2);
    std::optional<std::string_view> inline_value;
    if (const std::size_t eq = arg.find('='); eq != std::string_view::npos) {
      inline_value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
    }
    Option* option = nullptr;
    for (Option& o : options)
      if (o.name == arg) option = &o;
    if (option == nullptr) throw UsageError("unknown option '--" + std::string(arg) + "'");
    if (option->given) throw UsageError("--" + std::string(arg) + " is given twice");
    option->given = true;
    if (!option->takesValue) {
      if (inline_value) throw UsageError("--" + std::string(arg) + " takes no value");
      continue;
    }
    if (inline_value) {
      option->value = std::string(*inline_value);
    } else {
      if (i + 1 >= argc) throw UsageError("--" + std::string(arg) + " needs a value");
      option->value = std::string(argv[++i]);
    }
  }
  return positional;
}

inline Option& option(std::vector<Option>& options, std::string_view name) {
  for (Option& o : options)
    if (o.name == name) return o;
  throw std::logic_error("kiip: no option --" + std::string(name));
}

/// A whole argument as a finite double, else UsageError naming the option.
inline double parseNumber(std::string_view what, std::string_view text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [at, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || at != end || !std::isfinite(value))
    throw UsageError(std::string(what) + ": expected a number, found '" + std::string(text) + "'");
  return value;
}

/// A --gym START:END range in seconds (kiip solve and kiip live take the same frames).
struct GymRange {
  double start = 0.0;
  double end = 0.0;
};

inline GymRange parseGymRange(const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos)
    throw UsageError("--gym: expected START:END in seconds, found '" + text + "'");
  GymRange r;
  r.start = parseNumber("--gym START", std::string_view(text).substr(0, colon));
  r.end = parseNumber("--gym END", std::string_view(text).substr(colon + 1));
  if (r.start < 0.0) throw UsageError("--gym: START must not be negative");
  if (!(r.end > r.start)) throw UsageError("--gym: END must be after START");
  return r;
}

/// First frame index whose time (index / rate) is at or after `seconds`.
inline std::size_t firstFrameAt(double seconds, double rate) {
  const double k = std::ceil(seconds * rate - 1e-9);
  return k <= 0.0 ? 0 : static_cast<std::size_t>(k);
}

/// A whole argument as a non-negative integer, else UsageError naming the option.
inline std::uint64_t parseUnsigned(std::string_view what, std::string_view text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [at, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || at != end)
    throw UsageError(std::string(what) + ": expected a non-negative integer, found '" +
                     std::string(text) + "'");
  return value;
}

/// Lower-case extension without the dot ("c3d"), or "".
inline std::string extensionOf(std::string_view path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return {};
  std::string ext(path.substr(dot + 1));
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return ext;
}

/// Shortest round-trip form of a double ("0.1", "1e-09").
inline void appendNumber(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc() ? static_cast<std::size_t>(end - buffer) : 0);
}

/// A progress bar on stderr, drawn only when stdout is a terminal (so pipes, files and
/// tests never see it). Redraws at most once per percent.
class Progress {
 public:
  Progress(std::string_view label, std::size_t total);
  void update(std::size_t done) noexcept {
    if (!enabled_ || total_ == 0) return;
    const int percent = static_cast<int>(done * 100 / total_);
    if (percent == shown_) return;
    shown_ = percent;
    char bar[41];
    const int filled = percent * 40 / 100;
    for (int i = 0; i < 40; ++i) bar[i] = i < filled ? '#' : '.';
    bar[40] = '\0';
    std::fprintf(stderr, "\r%.*s [%s] %3d%%", static_cast<int>(label_.size()), label_.data(),
                 bar, percent);
    std::fflush(stderr);
  }
  void finish() noexcept {
    if (!enabled_ || finished_) return;
    update(total_);
    std::fputc('\n', stderr);
    finished_ = true;
  }
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

 private:
  std::string label_;
  std::size_t total_ = 0;
  int shown_ = -1;
  bool enabled_ = false;
  bool finished_ = false;
};

/// True when stdout is a terminal.
bool stdoutIsTerminal() noexcept;

/// A marker file read for the tool, with the axes it is interpreted in.
struct InputFile {
  std::string path;
  std::string format;  ///< "C3D" or "TRC"
  io::MarkerTrajectories trajectories;
  io::AxisMapping axes;
  std::string axesSource;  ///< why these axes ("POINT:Y_SCREEN +Z", "--up z", ...)
  std::string axesNote;    ///< a warning about the axes, or ""
  std::optional<io::C3dInfo> c3d;
  std::optional<io::TrcHeader> trc;
};

/// Reads a .c3d or .trc file (any case). A path with another extension is a UsageError;
/// an unreadable or malformed file is a kiip::Error (exit 1). `up` overrides the axes.
InputFile readInput(const std::string& path, std::optional<io::UpAxis> up);

/// Sets in.axes, in.axesSource and in.axesNote: from in.c3d's POINT:Y_SCREEN for a C3D
/// file (in.c3d set), TRC's y-up otherwise, `up` when given. What readInput does once it
/// has read the file; for readers that stream a file instead of holding it.
void chooseAxes(InputFile& in, std::optional<io::UpAxis> up);

/// The `--up` option's value, or nullopt when absent; UsageError when it is not y or z.
inline std::optional<io::UpAxis> upOption(const Option& up) {
  if (!up.value) return std::nullopt;
  const auto axis = io::parseUpAxis(*up.value);
  if (!axis) throw UsageError("--up: expected y or z, found '" + *up.value + "'");
  return axis;
}

/// --filter none|causal (kiip solve, kiip live): whether the causal filter
/// (kiip/filter/causal.hpp) runs after the solve; none when not given.
inline bool filterOption(const Option& filter) {
  if (!filter.value || *filter.value == "none") return false;
  if (*filter.value == "causal") return true;
  throw UsageError("--filter: expected none or causal, found '" + *filter.value + "'");
}

/// Writes a joints CSV: `frame,time,` then `<joint>.x,<joint>.y,<joint>.z` for every
/// topology joint; one row per frame, empty cells for joints not given.
class JointsCsv {
 public:
  /// Columns for `joint_names` (default: FullBody's joints); with `last_column`, one more
  /// column of that name after the joints (filled by cell() before endRow()).
  explicit JointsCsv(const std::string& path, const std::vector<std::string_view>& joint_names = {},
                     std::string_view last_column = {});
  ~JointsCsv();
  JointsCsv(const JointsCsv&) = delete;
  JointsCsv& operator=(const JointsCsv&) = delete;

  /// Starts the row of frame `frame` at `time` seconds; then call joint() for each joint
  /// in topology order, then endRow().
  void beginRow(std::size_t frame, double time);
  void joint(const Vec3d* position_in_file);
  /// The last column's cell, as given (no quoting: no commas in it).
  void cell(std::string_view text);
  void endRow();
  /// Flushes and closes; kiip::fail when the file could not be written.
  void close();

 private:
  void flushIfFull();
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  bool failed_ = false;
};

/// Replaces newlines so that a message is one line.
inline std::string oneLine(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') {
      out += "; ";
    } else if (c != '\r') {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out;
}

// Commands (argv[0] is "kiip", argv[1] the command name).
int runInfo(int argc, char** argv);
int runSynth(int argc, char** argv);
int runSolve(int argc, char** argv);
int runCalibrate(int argc, char** argv);
extern const char* const infoHelp;
extern const char* const synthHelp;
extern const char* const solveHelp;
extern const char* const calibrateHelp;

}  // namespace kiip::cli
