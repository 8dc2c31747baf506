// SPDX-License-Identifier: MIT
// `kiip live`: markers in (a file replayed in real time, or OSC over UDP), the pipeline
// (base pose, gym capture, calibration on its own thread, per-frame solve, optional
// retargeting) on a solve thread that never waits on the network, and the results out to
// Foxglove WebSocket clients, a browser page and a VMC receiver (live_server.cpp), with a
// status line. The solve thread hands frames over through lock-free queues only.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <kiip/calibration/base_pose.hpp>
#include <kiip/calibration/calibrate.hpp>
#include <kiip/calibration/report.hpp>
#include <kiip/config.hpp>
#include <kiip/io/calibration_file.hpp>
#include <kiip/io/frames.hpp>
#include <kiip/io/marker_set.hpp>
#include <kiip/io/reader_concept.hpp>
#include <kiip/retarget/retargeter.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>

#include "character.hpp"
#include "cli.hpp"
#include "live.hpp"
#include "live_command.hpp"
#include "live_osc.hpp"
#include "live_solve.hpp"

#ifndef KIIP_LIVE_WEB_DIR
#define KIIP_LIVE_WEB_DIR ""
#endif

namespace kiip::cli {

const char* const liveHelp =
    "usage: kiip live (TAKE.(c3d|trc) | --osc-in PORT) --markerset FILE\n"
    "                 [--gym START:END | --load-calibration FILE]\n"
    "                 [--character CHAR.bvh [--roles FILE] [--no-foot-planting]]\n"
    "                 [--ws [HOST:]PORT] [--vmc HOST[:PORT]] [--loop] [--speed X]\n"
    "                 [--duration SECONDS] [--up y|z] [--osc-units m|mm]\n"
    "                 [--filter none|causal] [--refine] [--covariance-weights]\n"
    "\n"
    "Takes labelled markers live, runs the pipeline (base pose, gym capture, calibration,\n"
    "solve, optional retargeting) and serves the results while it runs: Foxglove WebSocket\n"
    "(subprotocol foxglove.websocket.v1) and the browser view at http://HOST:PORT/ on the\n"
    "same port, and the retargeted character over the VMC protocol (OSC/UDP). A status line\n"
    "on stderr gives the rate, latency, clients and quality each second; a summary goes to\n"
    "stdout at the end. Nothing in the solve path waits on the network: a client that stops\n"
    "reading skips frames and is dropped after 2 s; a sender that stops, restarts or sends\n"
    "garbage is reported and survived with its calibration. Protocols: docs/live.md.\n"
    "\n"
    "sources:\n"
    "  TAKE.(c3d|trc)           replay the file in real time at its frame rate\n"
    "  --osc-in PORT            receive marker frames over OSC/UDP (docs/live.md: /kiip/labels,\n"
    "                           /kiip/frame, /kiip/marker)\n"
    "options:\n"
    "  --markerset FILE         which labels sit on which limb (as for kiip solve)\n"
    "  --gym START:END          calibrate from this gym range (seconds of stream time; a file:\n"
    "                           the same frames kiip solve --gym takes); the base pose is its\n"
    "                           first frame with every marker visible\n"
    "  --load-calibration FILE  solve with a saved calibration from the first frame\n"
    "                           (without either: markers only until the page asks to calibrate)\n"
    "  --character CHAR.bvh     retarget onto this character (VMC, the page, /character/*)\n"
    "  --roles FILE             the character's roles from a mapping file\n"
    "  --no-foot-planting       retarget without foot planting\n"
    "  --ws [HOST:]PORT         serve Foxglove WebSocket + the page on this port (0: any free)\n"
    "  --vmc HOST[:PORT]        send the character as VMC bundles (default port 39539)\n"
    "  --loop                   replay the file again and again (calibration kept)\n"
    "  --speed X                replay X times real time (default 1)\n"
    "  --duration SECONDS       stop after this long (default: the end of the file, or never)\n"
    "  --up y|z                 the input's up axis (file: as kiip solve; OSC: default y)\n"
    "  --osc-units m|mm         units of OSC coordinates (default m)\n"
    "  --filter none|causal     none (default): the raw per-frame solve; causal: every joint\n"
    "                           through constant-acceleration Kalman filters of past frames\n"
    "                           before it is retargeted and served (docs/accuracy.md)\n"
    "  --refine                 the joint-constrained refinement of every frame (as kiip\n"
    "                           solve --refine)\n"
    "  --covariance-weights     each joint from its limbs' 3x3 error models (as kiip solve\n"
    "                           --covariance-weights)\n"
    "  --web-dir DIR            where the page and three.js are (default: the build's copy)\n"
    "  --stall-seconds S        drop a client whose writes stall this long (default 2)\n"
    "  --realtime               run the solve and publish threads SCHED_FIFO (if permitted)\n"
    "  --wait-clients N         start replaying the file once N WebSocket clients have\n"
    "                           subscribed (at most 30 s; for tests and load runs)\n"
    "  --help                   this text\n";

namespace live {

const char* phaseName(Phase phase) noexcept {
  switch (phase) {
    case Phase::Uncalibrated: return "uncalibrated";
    case Phase::WaitingForGym: return "waiting for the gym";
    case Phase::CapturingGym: return "capturing the gym";
    case Phase::Calibrating: return "calibrating";
    case Phase::Solving: return "solving";
  }
  return "?";
}

bool raiseThreadPriority(int priority, std::string& why) noexcept {
  prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);  // 1 us: naps end when asked
  sched_param param{};
  param.sched_priority = priority;
  if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); e != 0) {
    why = e == EPERM ? "not permitted (needs CAP_SYS_NICE or an rtprio limit)" : "refused";
    return false;
  }
  return true;
}

namespace {

using Clock = std::chrono::steady_clock;
std::int64_t nowNs() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

std::atomic<bool>* g_stop = nullptr;
extern "C" void onSignal(int) {
  if (g_stop != nullptr) g_stop->store(true);
}

/// A file replayed in real time: a MarkerReader (poll never blocks) whose frame k is due
/// `k / (rate * speed)` seconds after the first poll. frame.time runs on across loops.
class FileReplay {
 public:
  FileReplay(const io::MarkerTrajectories& t, std::vector<int> columns, io::FileCoordinates coords,
             double speed, bool loop)
      : t_(t), columns_(std::move(columns)), coords_(coords), speed_(speed), loop_(loop) {}

  ReadResult poll(InputFrame& out) noexcept {
    const std::int64_t now = nowNs();
    if (start_ns_ == 0) start_ns_ = now;
    const std::size_t frames = t_.frameCount();
    if (!loop_ && next_ >= frames) return ReadResult::End;
    const auto due = start_ns_ + static_cast<std::int64_t>(static_cast<double>(next_) /
                                                          (t_.rate * speed_) * 1e9);
    if (now < due) {
      due_in_ns_ = due - now;
      return ReadResult::NoData;
    }
    const std::size_t index = next_ % frames;
    io::markerFrame(t_, index, std::span<const int>(columns_), coords_, out.frame);
    out.frame.time = static_cast<double>(next_) / t_.rate;
    out.index = static_cast<std::int64_t>(index);
    out.pass = static_cast<std::int64_t>(next_ / frames);
    out.inNs = due;
    ++next_;
    return ReadResult::Frame;
  }
  [[nodiscard]] std::string_view error() const noexcept { return {}; }
  /// How long until the next frame is due (after a NoData).
  [[nodiscard]] std::int64_t dueInNs() const noexcept { return due_in_ns_; }

 private:
  const io::MarkerTrajectories& t_;
  std::vector<int> columns_;
  io::FileCoordinates coords_;
  double speed_ = 1.0;
  bool loop_ = false;
  std::int64_t start_ns_ = 0, due_in_ns_ = 0;
  std::size_t next_ = 0;
};


std::pair<std::string, std::uint16_t> hostPort(const std::string& text, const char* what,
                                               std::uint16_t default_port, bool port_only_ok) {
  const std::size_t colon = text.rfind(':');
  std::string host;
  std::string port_text;
  if (colon == std::string::npos) {
    const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
    if (digits && port_only_ok) port_text = text;
    else host = text;
  } else {
    host = text.substr(0, colon);
    port_text = text.substr(colon + 1);
  }
  std::uint16_t port = default_port;
  if (!port_text.empty()) {
    const std::uint64_t p = parseUnsigned(what, port_text);
    if (p > 65535) throw UsageError(std::string(what) + ": port " + port_text + " is above 65535");
    port = static_cast<std::uint16_t>(p);
  }
  return {host, port};
}

std::string formatStatus(const Shared& s, double rate, bool osc) {
  char line[400];
  const int phase = s.phase.load();
  std::string sender;
  if (osc) {
    const int st = s.senderState.load();
    sender = st == 0 ? " | osc: waiting for a sender" : st == 1 ? " | osc: streaming" : " | osc: sender SILENT";
    if (const auto g = s.garbagePackets.load(); g > 0) sender += ", " + std::to_string(g) + " malformed";
    if (const auto r = s.senderRestarts.load(); r > 0) sender += ", " + std::to_string(r) + " restarts";
  }
  std::string quality;
  if (phase == static_cast<int>(Phase::Solving) || phase == static_cast<int>(Phase::CapturingGym) ||
      phase == static_cast<int>(Phase::Calibrating)) {
    char q[80];
    std::snprintf(q, sizeof q, "joints %d/%zu, residual %.2f mm", s.calculatedJoints.load(), J,
                  double(s.meanResidualMm.load()));
    quality = q;
  }
  if (phase == static_cast<int>(Phase::CapturingGym)) {
    char q[40];
    std::snprintf(q, sizeof q, " (gym %.0f%%)", double(s.gymProgress.load()) * 100.0);
    quality += q;
  }
  std::snprintf(line, sizeof line,
                "%.1f Hz in | %s%s%s | latency p50 %.2f p99 %.2f ms | ws %d clients, vmc %d | "
                "dropped %llu, skipped %llu%s",
                rate, phaseName(static_cast<Phase>(phase)), quality.empty() ? "" : ": ",
                quality.c_str(), double(s.latencyP50Ms.load()), double(s.latencyP99Ms.load()),
                s.clients.load(), s.vmcTargets.load(),
                static_cast<unsigned long long>(s.framesDropped.load()),
                static_cast<unsigned long long>(s.framesSkipped.load()), sender.c_str());
  return line;
}

}  // namespace
}  // namespace live

int runLive(int argc, char** argv) {
  using namespace live;
  std::vector<Option> options{{"markerset"}, {"gym"},      {"load-calibration"}, {"character"},
                              {"roles"},     {"no-foot-planting", false},        {"ws"},
                              {"vmc"},       {"loop", false}, {"speed"},         {"duration"},
                              {"up"},        {"osc-in"},    {"osc-units"},       {"web-dir"},
                              {"stall-seconds"}, {"wait-clients"}, {"realtime", false},
                              {"filter"},    {"refine", false},
                              {"covariance-weights", false}};
  const std::vector<std::string> positional = parseArguments(argc, argv, 2, options);
  const Option& osc_in = option(options, "osc-in");
  if (positional.size() > 1) throw UsageError("one TAKE file only, found '" + positional[1] + "'");
  if (positional.empty() && !osc_in.given)
    throw UsageError("no source: give a TAKE file or --osc-in PORT");
  if (!positional.empty() && osc_in.given)
    throw UsageError("a TAKE file and --osc-in exclude each other");
  const Option& markerset = option(options, "markerset");
  if (!markerset.value) throw UsageError("--markerset FILE is required");
  const Option& gym = option(options, "gym");
  const Option& load = option(options, "load-calibration");
  if (gym.given && load.given) throw UsageError("--gym and --load-calibration exclude each other");
  const Option& character = option(options, "character");
  const Option& roles = option(options, "roles");
  if (roles.given && !character.given) throw UsageError("--roles needs --character CHAR.bvh");
  if (option(options, "no-foot-planting").given && !character.given)
    throw UsageError("--no-foot-planting needs --character CHAR.bvh");
  if (character.value && extensionOf(*character.value) != "bvh")
    throw UsageError("--character: '" + *character.value + "' must be a .bvh file");
  const bool loop = option(options, "loop").given;
  if (loop && positional.empty()) throw UsageError("--loop needs a TAKE file");
  double speed = 1.0;
  if (const Option& o = option(options, "speed"); o.value) {
    if (positional.empty()) throw UsageError("--speed needs a TAKE file");
    speed = parseNumber("--speed", *o.value);
    if (!(speed > 0.0) || speed > 100.0) throw UsageError("--speed must be in (0, 100]");
  }
  double duration = -1.0;
  if (const Option& o = option(options, "duration"); o.value) {
    duration = parseNumber("--duration", *o.value);
    if (!(duration > 0.0)) throw UsageError("--duration must be positive");
  }
  double stall_seconds = 2.0;
  if (const Option& o = option(options, "stall-seconds"); o.value) {
    stall_seconds = parseNumber("--stall-seconds", *o.value);
    if (!(stall_seconds > 0.0)) throw UsageError("--stall-seconds must be positive");
  }
  int wait_clients = 0;
  if (const Option& o = option(options, "wait-clients"); o.value) {
    if (positional.empty()) throw UsageError("--wait-clients needs a TAKE file");
    if (!option(options, "ws").given) throw UsageError("--wait-clients needs --ws");
    const std::uint64_t n = parseUnsigned("--wait-clients", *o.value);
    if (n > 1000) throw UsageError("--wait-clients: at most 1000");
    wait_clients = static_cast<int>(n);
  }
  double osc_metres_per_unit = 1.0;
  if (const Option& o = option(options, "osc-units"); o.value) {
    if (!osc_in.given) throw UsageError("--osc-units needs --osc-in");
    if (*o.value == "mm") osc_metres_per_unit = 0.001;
    else if (*o.value != "m") throw UsageError("--osc-units: expected m or mm, found '" + *o.value + "'");
  }
  const std::optional<io::UpAxis> up = upOption(option(options, "up"));
  const bool causal_filter = filterOption(option(options, "filter"));
  ServerOptions server_options;
  server_options.stallSeconds = stall_seconds;
  const bool realtime = option(options, "realtime").given;
  server_options.realtime = realtime;
  // The solve thread (and the publisher, in the server) take this at their start.
  const auto raise = [realtime](const char* thread) {
    if (!realtime) return;
    std::string why;
    if (!raiseThreadPriority(thread[0] == 's' ? 30 : 20, why))
      std::fprintf(stderr, "kiip live: --realtime: the %s thread stays at normal priority: %s\n", thread, why.c_str());
  };
  if (const Option& o = option(options, "ws"); o.value) {
    auto [host, port] = hostPort(*o.value, "--ws", 0, true);
    if (!host.empty()) server_options.wsHost = host;
    server_options.ws = true;
    server_options.wsPort = port;
  }
  if (const Option& o = option(options, "vmc"); o.value) {
    auto [host, port] = hostPort(*o.value, "--vmc", 39539, false);
    if (host.empty()) throw UsageError("--vmc: expected HOST[:PORT], found '" + *o.value + "'");
    if (!character.given) throw UsageError("--vmc needs --character CHAR.bvh (VMC carries a character)");
    server_options.vmcHost = host;
    server_options.vmcPort = port;
  }
  std::uint16_t osc_port = 0;
  if (osc_in.value) {
    const std::uint64_t p = parseUnsigned("--osc-in", *osc_in.value);
    if (p == 0 || p > 65535) throw UsageError("--osc-in: expected a port 1-65535");
    osc_port = static_cast<std::uint16_t>(p);
  }
  GymRange range;
  if (gym.value) range = parseGymRange(*gym.value);
  server_options.webDir = option(options, "web-dir").value.value_or(KIIP_LIVE_WEB_DIR);

  // Set-up (failures are failed runs, exit 1).
  const io::MarkerSet<Topology> set = io::readMarkerSet<Topology>(*markerset.value);
  std::optional<retarget::Character> target;
  retarget::RetargetOptions retarget_options;
  retarget_options.footPlanting.enabled = !option(options, "no-foot-planting").given;
  if (character.value) target = loadCharacter(*character.value, roles.value);
  server_options.character = target ? &*target : nullptr;

  std::optional<InputFile> in;
  std::vector<int> columns;
  io::FileCoordinates coords;
  GymPlan plan;
  std::size_t gym_capacity = 0;
  if (!positional.empty()) {
    in = readInput(positional[0], up);
    const io::MarkerTrajectories& t = in->trajectories;
    if (!(t.rate > 0.0)) fail(("'" + in->path + "' has no frame rate").c_str());
    if (t.frameCount() == 0) fail(("'" + in->path + "' has no frames").c_str());
    coords = io::fileCoordinates(t, in->axes);
    columns = io::mapMarkers(set, t.labels);
    if (gym.given) {
      plan.indexBased = true;
      plan.begin = static_cast<std::int64_t>(firstFrameAt(range.start, t.rate));
      plan.end = static_cast<std::int64_t>(std::min(firstFrameAt(range.end, t.rate), t.frameCount()));
      if (plan.begin >= static_cast<std::int64_t>(t.frameCount()))
        fail("--gym starts after the last frame");
      if (plan.end <= plan.begin) fail("--gym holds no frame");
      gym_capacity = static_cast<std::size_t>(plan.end - plan.begin);
    }
    std::printf("input: %s (%s, %zu frames at %g Hz, %s), replayed at %gx%s\n", in->path.c_str(),
                in->format.c_str(), t.frameCount(), t.rate, t.units.c_str(), speed,
                loop ? ", looped" : "");
    char rate[80];
    std::snprintf(rate, sizeof rate, "file %g Hz x %g", t.rate, speed);
    server_options.rateText = rate;
  } else {
    if (gym.given) {
      plan.startTime = range.start;
      plan.endTime = range.end;
    }
    std::printf("input: OSC on UDP port %u (%s, %s-up)\n", unsigned(osc_port),
                osc_metres_per_unit == 1.0 ? "m" : "mm",
                up && *up == io::UpAxis::Z ? "z" : "y");
    server_options.rateText = "OSC";
  }
  // Page-driven calibration or an OSC gym: room for 60 s at 240 Hz.
  gym_capacity = std::max<std::size_t>(gym_capacity, 14400);

  Shared shared;
  auto queue = std::make_unique<PublishQueue>();
  const std::size_t character_joints = target ? target->size() : 0;
  queue->forEachSlot([&](LiveFrame& f) { f.character = retarget::CharacterPose<double>(character_joints); });
  SolveLoop solve(shared, *queue, target ? &*target : nullptr, retarget_options, gym_capacity);
  solve.useCausalFilter(causal_filter);
  solve.useRefinement(option(options, "refine").given);
  solve.useCovarianceWeights(option(options, "covariance-weights").given);
  if (causal_filter)
    std::printf("filter: causal, %.*s\n", static_cast<int>(filter::causalFilterDescription.size()),
                filter::causalFilterDescription.data());
  if (load.value) {
    auto engine = std::make_unique<Engine>();
    engine->calibration = io::loadCalibration<double, Topology>(*load.value, topologyName);
    engine->generation = 1;
    engine->solver.emplace(engine->calibration, solve.solveOptions());
    if (target) {
      engine->retargeter.emplace(*target, engine->calibration, retarget_options);
      engine->characterPose = engine->retargeter->makePose();
      server_options.characterUnitsPerMetre = engine->retargeter->scale();
    }
    shared.setReport("calibration loaded from " + *load.value, std::string());
    std::printf("calibration: loaded from %s\n", load.value->c_str());
    solve.useEngine(std::move(engine));
  } else if (gym.given) {
    solve.planGym(plan);
    std::printf("calibration: from the gym %g s to %g s\n", range.start, range.end);
  } else {
    std::printf("calibration: none yet (the page's Calibrate button starts one)\n");
  }
  if (target && load.value)
    printCharacter(*target, "'" + *character.value + "'", server_options.characterUnitsPerMetre,
                   "character units");
  else if (target)
    std::printf("character: '%s', %zu joints (its scale follows from the calibration)\n",
                character.value->c_str(), target->size());

  Server server(server_options, shared, *queue);
  server.start();
  if (server_options.ws)
    std::printf("serving: http://%s:%u/ (Foxglove WebSocket foxglove.websocket.v1 on the same port)\n",
                server_options.wsHost.value_or("localhost").c_str(), unsigned(server.wsPort()));
  if (server_options.vmcHost)
    std::printf("sending: VMC to %s:%u\n", server_options.vmcHost->c_str(), unsigned(server_options.vmcPort));
  std::fflush(stdout);

  g_stop = &shared.stop;
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  // The solve thread.
  std::thread solver_thread;
  std::unique_ptr<OscSource> osc;
  auto input_queue = std::make_unique<InputQueue>();
  if (in) {
    solver_thread = std::thread([&] {
      raise("solve");
      const auto wait_until = Clock::now() + std::chrono::seconds(30);
      while (shared.subscribedClients.load() < wait_clients && Clock::now() < wait_until &&
             !shared.stop.load())
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      shared.sourceStarted.store(true);
      FileReplay replay(in->trajectories, columns, coords, speed, loop);
      InputFrame frame;
      while (!shared.stop.load(std::memory_order_relaxed)) {
        const ReadResult r = replay.poll(frame);
        if (r == ReadResult::Frame) {
          frame.readNs = nowNs();
          solve.process(frame);
        } else if (r == ReadResult::End) {
          shared.sourceEnded.store(true);
          break;
        } else {
          std::this_thread::sleep_for(
              std::chrono::nanoseconds(std::min<std::int64_t>(replay.dueInNs(), 100000)));
        }
      }
    });
  } else {
    std::vector<std::string> labels(M);
    for (std::size_t l = 0; l < L; ++l)
      for (std::size_t m = 0; m < set.labels[l].size(); ++m)
        labels[static_cast<std::size_t>(Traits::markerOffset[l]) + m] = set.labels[l][m];
    osc = std::make_unique<OscSource>(osc_port, labels, io::FileCoordinates{io::AxisMapping{up.value_or(io::UpAxis::Y)}, osc_metres_per_unit},
                                      shared, *input_queue);
    osc->start();
    shared.sourceStarted.store(true);
    solver_thread = std::thread([&] {
      raise("solve");
      while (!shared.stop.load(std::memory_order_relaxed)) {
        InputFrame* frame = input_queue->front();
        if (frame == nullptr) {
          std::this_thread::sleep_for(std::chrono::microseconds(50));
          continue;
        }
        frame->readNs = nowNs();
        solve.process(*frame);
        input_queue->pop();
      }
    });
  }

  // The status line, once a second; phase changes as they happen.
  const bool terminal = isatty(STDERR_FILENO) == 1;
  auto started = Clock::now();
  bool source_started = false;
  auto last_status = started;
  std::uint64_t last_frames = 0;
  int last_phase = -1;
  while (!shared.stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto now = Clock::now();
    if (shared.sourceEnded.load() && shared.framesPublished.load() == shared.framesIn.load() - shared.framesDropped.load() &&
        queue->size() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the last writes out
      break;
    }
    if (!source_started && shared.sourceStarted.load()) {
      source_started = true;
      started = now;  // --duration counts from the first frame, not from waiting for clients
    }
    if (duration > 0 && source_started && std::chrono::duration<double>(now - started).count() >= duration)
      break;
    if (const int p = shared.phase.load(); p != last_phase) {
      if (last_phase >= 0 || p != 0)
        std::fprintf(stderr, "%skiip live: %s\n", terminal ? "\r\033[K" : "", phaseName(static_cast<Phase>(p)));
      last_phase = p;
    }
    if (now - last_status >= std::chrono::seconds(1)) {
      const std::uint64_t frames = shared.framesIn.load();
      const double rate = double(frames - last_frames) / std::chrono::duration<double>(now - last_status).count();
      last_frames = frames;
      last_status = now;
      const std::string line = formatStatus(shared, rate, osc != nullptr);
      if (terminal) std::fprintf(stderr, "\r\033[K%s", line.c_str());
      else std::fprintf(stderr, "status: %s\n", line.c_str());
    }
  }
  if (terminal) std::fputc('\n', stderr);
  shared.stop.store(true);
  solver_thread.join();
  solve.finish();
  if (osc) osc->stop();
  server.stop();

  const std::uint64_t frames = shared.framesIn.load();
  const double span = double(shared.lastInNs.load() - shared.firstInNs.load()) * 1e-9;
  const double rate = frames > 1 && span > 0 ? double(frames - 1) / span : 0.0;
  std::printf("live: %llu frames in over %.3f s: %.3f Hz", static_cast<unsigned long long>(frames), span, rate);
  if (in) {
    const double expected = in->trajectories.rate * speed;
    std::printf(" (file %g Hz x %g: %+.3f %%)", in->trajectories.rate, speed,
                expected > 0 ? (rate / expected - 1.0) * 100.0 : 0.0);
  }
  std::printf("\n  frames solved: %llu; rejected by the solver: %llu; dropped by the server: %llu\n",
              static_cast<unsigned long long>(shared.framesSolved.load()),
              static_cast<unsigned long long>(shared.framesRejected.load()),
              static_cast<unsigned long long>(shared.framesDropped.load()));
  if (osc)
    std::printf("  osc: %llu packets, %llu malformed, %llu sender restarts\n",
                static_cast<unsigned long long>(shared.packetsIn.load()),
                static_cast<unsigned long long>(shared.garbagePackets.load()),
                static_cast<unsigned long long>(shared.senderRestarts.load()));
  if (server_options.ws) {
    const LatencySummary l = server.wsLatency();
    std::printf("  ws: %llu messages, latency frame in -> message out p50 %.3f ms, p99 %.3f ms, max %.3f ms "
                "(%llu frames); clients dropped %llu, frames skipped %llu\n",
                static_cast<unsigned long long>(server.wsMessages()), l.p50Ms, l.p99Ms, l.maxMs,
                static_cast<unsigned long long>(l.count),
                static_cast<unsigned long long>(shared.clientsDropped.load()),
                static_cast<unsigned long long>(shared.framesSkipped.load()));
  }
  if (server_options.vmcHost) {
    const LatencySummary l = server.vmcLatency();
    std::printf("  vmc: %llu bundles, latency frame in -> bundle sent p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
                static_cast<unsigned long long>(server.vmcBundles()), l.p50Ms, l.p99Ms, l.maxMs);
  }
  {
    const std::lock_guard<std::mutex> lock(shared.reportMutex);
    if (!shared.statusText.empty()) std::printf("  calibration: %s\n", shared.statusText.c_str());
  }
  return 0;
}

}  // namespace kiip::cli
