// SPDX-License-Identifier: MIT
// `kiip live --osc-in PORT`: labelled marker frames over OSC/UDP (docs/live.md), received on
// their own thread and handed to the solve thread through a lock-free queue. A sender that
// stops, restarts or sends garbage is reported (Shared's counters, one-line messages on
// stderr) and never reaches the solver as a broken frame.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <kiip/io/frames.hpp>

#include "live.hpp"

namespace kiip::cli::live {

/// A frame as a source delivers it to the solve thread.
struct InputFrame {
  Frame frame;
  std::int64_t index = 0;  ///< file frame index / sender's frame number
  std::int64_t pass = 0;   ///< replay pass of a looped file
  std::int64_t inNs = 0;   ///< when it came in (file: when it was due), steady clock
  std::int64_t readNs = 0; ///< when the solve thread took it
};
using InputQueue = SpscQueue<InputFrame, 1024>;

class OscSource {
 public:
  /// `labels[k]`: marker slot k's label in the marker set. Coordinates arrive in `coords`'
  /// units and axes.
  OscSource(std::uint16_t port, std::vector<std::string> labels, io::FileCoordinates coords,
            Shared& shared, InputQueue& queue);
  ~OscSource();
  OscSource(const OscSource&) = delete;
  OscSource& operator=(const OscSource&) = delete;
  /// Binds the port (kiip::fail when taken) and starts receiving.
  void start();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kiip::cli::live
