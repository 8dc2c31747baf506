// SPDX-License-Identifier: MIT
// The OSC marker source of `kiip live` (live_osc.hpp): Boost.Asio UDP on its own thread,
// kiip/stream/osc.hpp to parse, the address scheme of docs/live.md.
#include "live_osc.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <thread>

#include <utility>  // before Asio: Boost 1.74 uses std::exchange without it

#include <boost/asio.hpp>

#include <kiip/config.hpp>
#include <kiip/stream/osc.hpp>

namespace kiip::cli::live {

namespace asio = boost::asio;
using udp = asio::ip::udp;
namespace osc = kiip::stream::osc;

namespace {
std::int64_t steadyNs() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
constexpr std::size_t maxLabels = 512;
}  // namespace

struct OscSource::Impl {
  Impl(std::uint16_t p, std::vector<std::string> l, io::FileCoordinates c, Shared& s, InputQueue& q)
      : port(p), labels(std::move(l)), coords(c), shared(s), queue(q), socket(io), timer(io) {
    for (std::size_t k = 0; k < maxLabels; ++k) slotOf[k] = k < M ? static_cast<int>(k) : -1;
  }

  std::uint16_t port;
  std::vector<std::string> labels;  // the marker set's, by slot
  io::FileCoordinates coords;
  Shared& shared;
  InputQueue& queue;
  asio::io_context io;
  udp::socket socket;
  asio::steady_timer timer;
  udp::endpoint from;
  std::array<char, 65536> packet{};
  std::thread thread;

  // The sender's announced labels: index -> marker slot (or -1). Identity until announced.
  std::array<int, maxLabels> slotOf{};
  bool announced = false;
  // The frame being built from /kiip/marker messages.
  Frame building;
  bool haveMarkers = false;
  std::int64_t lastFrame = std::numeric_limits<std::int64_t>::min();
  std::int64_t lastPacketNs = 0;
  std::int64_t lastGarbageLogNs = 0;
  std::uint64_t garbageSinceLog = 0;

  void clearBuilding() noexcept {
    for (auto& m : building.markers) {
      m.position = Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());
      m.quality = MarkerQuality::Bad;
    }
    building.count = M;
    haveMarkers = false;
  }

  void setMarker(int slot, double x, double y, double z) noexcept {
    if (slot < 0 || slot >= static_cast<int>(M)) return;
    Marker<double>& m = building.markers[static_cast<std::size_t>(slot)];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;  // missing
    m.position = coords.toKiip(Vec3d(x, y, z));
    m.quality = MarkerQuality::Good;
    haveMarkers = true;
  }

  int slotOfLabel(std::string_view label) const noexcept {
    for (std::size_t k = 0; k < labels.size(); ++k)
      if (labels[k] == label) return static_cast<int>(k);
    // Subject:LABEL as in files.
    if (const std::size_t colon = label.rfind(':'); colon != std::string_view::npos)
      return slotOfLabel(label.substr(colon + 1));
    return -1;
  }

  /// Returns nullptr, or why the message is malformed.
  const char* onMessage(osc::Message m, std::int64_t in_ns) {
    const std::string_view address = m.address();
    osc::Argument a;
    if (address == "/kiip/labels") {
      std::size_t k = 0;
      std::string unknown;
      while (m.next(a)) {
        if (a.type != 's' && a.type != 'S') return "/kiip/labels takes strings only";
        if (k >= maxLabels) return "/kiip/labels: more than 512 labels";
        slotOf[k] = slotOfLabel(a.text);
        if (slotOf[k] < 0 && unknown.size() < 200) unknown += (unknown.empty() ? "" : ", ") + std::string(a.text);
        ++k;
      }
      if (m.error() != nullptr) return m.error();
      for (std::size_t r = k; r < maxLabels; ++r) slotOf[r] = -1;
      if (!announced || !unknown.empty())
        std::fprintf(stderr, "kiip live: osc: %zu labels announced%s%s\n", k,
                     unknown.empty() ? "" : "; not in the marker set (ignored): ", unknown.c_str());
      announced = true;
      return nullptr;
    }
    if (address == "/kiip/marker") {
      // /kiip/marker LABEL|INDEX x y z
      if (!m.next(a)) return "/kiip/marker needs a label or index and x y z";
      int slot = -1;
      if (a.type == 's' || a.type == 'S') slot = slotOfLabel(a.text);
      else if (a.type == 'i' || a.type == 'h')
        slot = a.integer >= 0 && a.integer < static_cast<std::int64_t>(maxLabels)
                   ? slotOf[static_cast<std::size_t>(a.integer)] : -1;
      else return "/kiip/marker: the first argument must be a label or an index";
      double xyz[3];
      for (double& v : xyz) {
        if (!m.next(a) || !a.number(v)) return "/kiip/marker: x y z must be numbers";
      }
      setMarker(slot, xyz[0], xyz[1], xyz[2]);
      return nullptr;
    }
    if (address == "/kiip/frame") {
      // /kiip/frame FRAME TIME [x y z per indexed marker]
      double frame_number = 0, time = 0;
      if (!m.next(a) || !a.number(frame_number)) return "/kiip/frame: FRAME must be a number";
      if (!m.next(a) || !a.number(time) || !std::isfinite(time))
        return "/kiip/frame: TIME (seconds) must be a number";
      const std::size_t coordinates = m.argumentCount() - 2;
      if (coordinates % 3 != 0) return "/kiip/frame: coordinates are not x y z triples";
      for (std::size_t k = 0; k < coordinates / 3; ++k) {
        double xyz[3];
        for (double& v : xyz)
          if (!m.next(a) || !a.number(v)) return "/kiip/frame: coordinates must be numbers";
        setMarker(k < maxLabels ? slotOf[k] : -1, xyz[0], xyz[1], xyz[2]);
      }
      commit(static_cast<std::int64_t>(frame_number), time, in_ns);
      return nullptr;
    }
    return nullptr;  // other addresses are ignored, as OSC receivers do
  }

  void commit(std::int64_t frame_number, double time, std::int64_t in_ns) {
    if (lastFrame != std::numeric_limits<std::int64_t>::min() && frame_number < lastFrame) {
      shared.senderRestarts.fetch_add(1);
      std::fprintf(stderr,
                   "kiip live: osc: sender restarted (frame %lld after %lld); calibration kept\n",
                   static_cast<long long>(frame_number), static_cast<long long>(lastFrame));
    }
    lastFrame = frame_number;
    InputFrame* slot = queue.tryPush();
    if (slot == nullptr) {
      shared.framesDropped.fetch_add(1, std::memory_order_relaxed);
    } else {
      slot->frame = building;
      slot->frame.time = time;
      slot->index = frame_number;
      slot->pass = 0;
      slot->inNs = in_ns;
      queue.push();
    }
    clearBuilding();
  }

  void onPacket(std::size_t size) {
    const std::int64_t in_ns = steadyNs();
    shared.packetsIn.fetch_add(1, std::memory_order_relaxed);
    if (shared.senderState.load() == 2)
      std::fprintf(stderr, "kiip live: osc: sender back after %.1f s\n",
                   double(in_ns - lastPacketNs) * 1e-9);
    shared.senderState.store(1);
    lastPacketNs = in_ns;
    const char* error = nullptr;
    const osc::ParseResult r = osc::parse(std::span<const char>(packet.data(), size), [&](osc::Message m) {
      if (error == nullptr) error = onMessage(m, in_ns);
    });
    if (r.error != nullptr) error = r.error;
    if (error != nullptr) {
      clearBuilding();
      shared.garbagePackets.fetch_add(1);
      ++garbageSinceLog;
      if (in_ns - lastGarbageLogNs > 1000000000) {
        std::fprintf(stderr, "kiip live: osc: %llu malformed packet%s from %s:%u (ignored): %s\n",
                     static_cast<unsigned long long>(garbageSinceLog), garbageSinceLog == 1 ? "" : "s",
                     from.address().to_string().c_str(), unsigned(from.port()), error);
        lastGarbageLogNs = in_ns;
        garbageSinceLog = 0;
      }
    }
  }

  void receive() {
    socket.async_receive_from(asio::buffer(packet), from, [this](boost::system::error_code ec, std::size_t n) {
      if (ec == asio::error::operation_aborted) return;
      if (!ec) onPacket(n);
      receive();
    });
  }

  void watch() {
    timer.expires_after(std::chrono::milliseconds(100));
    timer.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      if (shared.senderState.load() == 1 && steadyNs() - lastPacketNs > 500000000) {
        shared.senderState.store(2);
        std::fprintf(stderr, "kiip live: osc: sender silent for 0.5 s (last frame %lld); waiting, calibration kept\n",
                     static_cast<long long>(lastFrame));
      }
      watch();
    });
  }
};

OscSource::OscSource(std::uint16_t port, std::vector<std::string> labels, io::FileCoordinates coords,
                     Shared& shared, InputQueue& queue)
    : impl_(std::make_unique<Impl>(port, std::move(labels), coords, shared, queue)) {}

OscSource::~OscSource() { stop(); }

void OscSource::start() {
  Impl& d = *impl_;
  boost::system::error_code ec;
  d.socket.open(udp::v4(), ec);
  if (!ec) d.socket.bind(udp::endpoint(udp::v4(), d.port), ec);
  if (ec) fail(("--osc-in: cannot listen on UDP port " + std::to_string(d.port) + ": " + ec.message()).c_str());
  // Room for bursts: a few hundred frames queued in the kernel while the thread is busy.
  d.socket.set_option(asio::socket_base::receive_buffer_size(4 << 20), ec);
  d.clearBuilding();
  d.receive();
  d.watch();
  d.thread = std::thread([&d] { d.io.run(); });
}

void OscSource::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  impl_->io.stop();
  impl_->thread.join();
}

}  // namespace kiip::cli::live
