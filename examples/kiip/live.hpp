// SPDX-License-Identifier: MIT
// `kiip live`'s parts, shared by live.cpp (sources, the solve thread, the command) and
// live_server.cpp (the Foxglove WebSocket + HTTP server and the VMC sender): the frame the
// solve thread hands to the publisher, and the counters every thread updates.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <kiip/core/marker.hpp>
#include <kiip/retarget/character.hpp>
#include <kiip/retarget/character_pose.hpp>
#include <kiip/runtime/spsc_queue.hpp>
#include <kiip/solve/pose.hpp>

#include "cli.hpp"

namespace kiip::cli::live {

inline constexpr std::size_t M = Traits::markerCount;
inline constexpr std::size_t J = Traits::jointCount;
inline constexpr std::size_t L = Traits::limbCount;
using Frame = MarkerFrame<double, M>;

/// Where the live calibration flow is (the original's tasks, driven from the command line
/// or the page).
enum class Phase : std::uint8_t {
  Uncalibrated,    ///< no calibration; markers only
  WaitingForGym,   ///< --gym START not reached yet
  CapturingGym,    ///< storing gym frames
  Calibrating,     ///< calibration runs on its own thread; the old one (if any) still solves
  Solving,         ///< calibrated: every frame solved
};
const char* phaseName(Phase phase) noexcept;

/// One frame as the solve thread publishes it. Sized once at set-up (the character's
/// vectors), then only overwritten: no allocation per frame.
struct LiveFrame {
  std::uint64_t sequence = 0;   ///< frames in, from 1
  std::int64_t sourceFrame = 0; ///< the file's frame index or the sender's frame number
  std::int64_t inNs = 0;        ///< steady clock (ns) when the frame came in
  Frame markers;
  /// Per marker: distance from where its limb's fit puts it (metres); NaN when missing,
  /// -1 when its limb was not fitted.
  std::array<float, M> markerResidual{};
  Phase phase = Phase::Uncalibrated;
  float gymProgress = 0.f;      ///< 0..1 while capturing
  std::uint32_t calibration = 0;  ///< which calibration solved it (0: none)
  bool solved = false;
  ActorPose<double, Topology> pose;
  bool hasCharacter = false;
  double characterScale = 1.0;  ///< character units per actor metre (the retargeter's)
  retarget::CharacterPose<double> character;
};

inline constexpr std::size_t publishQueueSize = 256;
using PublishQueue = SpscQueue<LiveFrame, publishQueueSize>;

/// Counters and requests shared by the threads. Frame-path writers use relaxed atomics.
struct Shared {
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> framesIn{0}, framesSolved{0}, framesPublished{0},
      framesDropped{0}, framesRejected{0};
  std::atomic<std::int64_t> firstInNs{0}, lastInNs{0};
  std::atomic<int> phase{0};
  std::atomic<int> calculatedJoints{0};
  std::atomic<float> meanResidualMm{0.f};
  std::atomic<float> gymProgress{0.f};
  std::atomic<bool> sourceEnded{false};
  std::atomic<bool> sourceStarted{false};  ///< after --wait-clients; --duration counts from here

  // From the page: {"op":"kiip.calibrate","seconds":S}.
  std::atomic<bool> calibrateRequest{false};
  std::atomic<double> calibrateSeconds{10.0};

  // The source's health (OSC): sender state and malformed packets.
  std::atomic<int> senderState{0};  ///< 0 waiting, 1 streaming, 2 silent
  std::atomic<std::uint64_t> garbagePackets{0}, senderRestarts{0}, packetsIn{0};

  // Publisher figures, updated once per second by the server thread.
  std::atomic<int> clients{0}, vmcTargets{0};
  std::atomic<int> subscribedClients{0};  ///< clients subscribed to at least one channel
  std::atomic<std::uint64_t> clientsDropped{0}, framesSkipped{0};
  std::atomic<float> latencyP50Ms{0.f}, latencyP99Ms{0.f};

  // The calibration report: text and generation, written at calibration (set-up).
  std::mutex reportMutex;
  std::string reportText;
  std::string statusText;  ///< the last calibration step's outcome, one line
  std::atomic<std::uint32_t> reportGeneration{0};

  void setReport(std::string status, std::string report) {
    {
      const std::lock_guard<std::mutex> lock(reportMutex);
      statusText = std::move(status);
      reportText = std::move(report);
    }
    reportGeneration.fetch_add(1, std::memory_order_release);
  }
};

/// --realtime: SCHED_FIFO (priority `priority`) and 1 us timer slack for the calling thread.
/// Returns false, with the reason in `why`, when the system refuses (no CAP_SYS_NICE or
/// RLIMIT_RTPRIO); the thread then runs on at normal priority.
bool raiseThreadPriority(int priority, std::string& why) noexcept;

/// What the server publishes and where.
struct ServerOptions {
  std::optional<std::string> wsHost;  ///< bind address (default all interfaces)
  std::uint16_t wsPort = 0;
  bool ws = false;
  std::optional<std::string> vmcHost;
  std::uint16_t vmcPort = 0;
  std::string webDir;                 ///< the page and three.js, served over HTTP
  const retarget::Character* character = nullptr;
  double characterUnitsPerMetre = 1.0;  ///< the retargeter's scale
  double stallSeconds = 2.0;          ///< a client whose writes stall this long is dropped
  std::string rateText;               ///< "file 240 Hz" etc., for the page
  bool realtime = false;              ///< raise the publisher thread's priority
};

/// Latencies (ns) of every message sent, with percentiles. Kept by the server thread.
struct LatencySummary {
  std::uint64_t count = 0;
  double p50Ms = 0, p99Ms = 0, maxMs = 0;
};

/// The publishing side: HTTP page + Foxglove WebSocket on one port, VMC over UDP. It runs
/// on its own thread, takes LiveFrames from `queue` and never makes the solve thread wait.
class Server {
 public:
  Server(ServerOptions options, Shared& shared, PublishQueue& queue);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;
  /// Binds the sockets (kiip::fail with the reason when a port is taken) and starts the thread.
  void start();
  void stop();
  /// The port the WebSocket listens on (after start; useful with --ws 0).
  [[nodiscard]] std::uint16_t wsPort() const noexcept;
  /// After stop(): latency from frame in to message out, WebSocket and VMC.
  [[nodiscard]] LatencySummary wsLatency() const;
  [[nodiscard]] LatencySummary vmcLatency() const;
  [[nodiscard]] std::uint64_t wsMessages() const;
  [[nodiscard]] std::uint64_t vmcBundles() const;

  struct Impl;  ///< live_server.cpp (public so that its client sessions can name it)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace kiip::cli::live
