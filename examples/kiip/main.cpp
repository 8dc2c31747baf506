// SPDX-License-Identifier: MIT
// The kiip command-line tool: inspects marker files, generates the synthetic actor, and
// calibrates and solves takes. This file holds the command table and the exit-code rules:
// 0 success, 2 bad usage (a one-line reason and a hint to --help), 1 a failed run.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <string_view>

#include <kiip/config.hpp>
#include <kiip/version.hpp>

#include "cli.hpp"
#include "demo.hpp"
#ifdef KIIP_HAVE_LIVE
#include "live_command.hpp"
#endif

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* const* help;  ///< the command's --help text (nullptr: the command prints it)
  const char* summary;
};

// The demo entry is the hook for examples/kiip/demo.cpp (runDemo, declared in demo.hpp).
const Command commands[] = {
    {"info", kiip::cli::runInfo, &kiip::cli::infoHelp,
     "describe a C3D or TRC file: rate, frames, markers, units, axes, gaps"},
    {"synth", kiip::cli::runSynth, &kiip::cli::synthHelp,
     "write the synthetic actor (with its marker set and ground truth)"},
    {"solve", kiip::cli::runSolve, &kiip::cli::solveHelp,
     "calibrate from a gym range (or load a calibration) and solve every frame"},
    {"calibrate", kiip::cli::runCalibrate, &kiip::cli::calibrateHelp,
     "calibrate from several trials (static, hip, knee, ...) and save the calibration"},
    {"demo", kiip::cli::runDemo, nullptr, nullptr},
#ifdef KIIP_HAVE_LIVE
    {"live", kiip::cli::runLive, &kiip::cli::liveHelp,
     "markers in live (a file in real time, or OSC), skeleton and character out\n"
     "          (Foxglove WebSocket, VMC, a browser view)"},
#endif
};

void printUsage(std::FILE* to) {
  std::fprintf(to,
               "kiip %d.%d.%d: optical motion capture to skeleton, from files\n\n"
               "usage: kiip <command> [options]   (kiip <command> --help for details)\n\n"
               "commands:\n",
               KIIP_VERSION_MAJOR, KIIP_VERSION_MINOR, KIIP_VERSION_PATCH);
  for (const Command& c : commands)
    std::fprintf(to, "  %-7s %s\n", c.name, c.summary != nullptr ? c.summary : kiip::cli::demoSummary);
  std::fputs("\nTopology: FullBody (17 limbs, 16 joints, 62 markers).\n"
             "Exit codes: 0 success, 1 failed run, 2 bad usage.\n",
             to);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs("kiip: no command given\nTry 'kiip --help'.\n", stderr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    printUsage(stdout);
    return 0;
  }
  if (name == "--version") {
    std::printf("kiip %d.%d.%d\n", KIIP_VERSION_MAJOR, KIIP_VERSION_MINOR, KIIP_VERSION_PATCH);
    return 0;
  }
  const Command* command = nullptr;
  for (const Command& c : commands)
    if (name == c.name) command = &c;
  if (command == nullptr) {
    std::fprintf(stderr, "kiip: unknown command '%s'\nTry 'kiip --help'.\n", argv[1]);
    return 2;
  }
  try {
    return command->run(argc, argv);
  } catch (const kiip::cli::HelpRequested&) {
    if (command->help != nullptr) std::fputs(*command->help, stdout);
    return 0;
  } catch (const kiip::cli::UsageError& e) {
    std::fprintf(stderr, "kiip %s: %s\nTry 'kiip %s --help'.\n", command->name,
                 kiip::cli::oneLine(e.what()).c_str(), command->name);
    return 2;
  } catch (const std::exception& e) {
    // kiip::Error from the library (a bad file, a failed calibration) and I/O failures.
    std::fprintf(stderr, "kiip %s: %s\n", command->name, kiip::cli::oneLine(e.what()).c_str());
    return 1;
  }
}
