// SPDX-License-Identifier: MIT
// A reader for a vendor SDK with a callback API. The fake SDK below stands in for the real
// one (PhaseSpace, Vicon DataStream, NatNet...): it calls back on its own thread with an
// array of labelled markers in millimetres, z-up. The reader converts each frame into Kiip's
// frame and hands it over through a triple buffer, so neither side ever waits.
#include <kiip/pipeline.hpp>
#include <kiip/synth/actor.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <thread>

// ---- the vendor's SDK (fake) ----------------------------------------------------------
namespace vendor {

struct Marker {
  int id;            // the vendor's marker id, 0..count-1
  float x, y, z;     // millimetres, z-up
  float condition;   // < 0: not seen this frame
};

class Client {
 public:
  using Callback = std::function<void(const Marker*, int count, double time)>;
  void onFrame(Callback callback) { callback_ = std::move(callback); }
  void connect() {
    running_ = true;
    thread_ = std::thread([this] {
      const kiip::synth::Actor actor({.gymSeconds = 6, .performanceSeconds = 3});
      kiip::MarkerFrame<double, 62> frame;
      Marker markers[62];
      for (std::size_t k = 0; k < actor.frameCount() && running_; ++k) {
        actor.frame(k, frame);
        for (int m = 0; m < 62; ++m) {
          const auto& p = frame.markers[static_cast<std::size_t>(m)];
          // Kiip's (x, y, z) y-up metres -> the vendor's (x, -z, y) z-up millimetres.
          markers[m] = {m, static_cast<float>(p.position.x() * 1000),
                        static_cast<float>(-p.position.z() * 1000),
                        static_cast<float>(p.position.y() * 1000), p.visible() ? 1.0f : -1.0f};
        }
        callback_(markers, 62, frame.time);
        std::this_thread::sleep_for(std::chrono::microseconds(300));
      }
      finished_ = true;
    });
  }
  void disconnect() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  [[nodiscard]] bool finished() const { return finished_; }

 private:
  Callback callback_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> finished_{false};
};

}  // namespace vendor

// ---- the Kiip reader for it -------------------------------------------------------------
class VendorReader {
 public:
  using Frame = kiip::MarkerFrame<double, 62>;

  VendorReader() {
    client_.onFrame([this](const vendor::Marker* markers, int count, double time) {
      // The SDK's thread: convert into Kiip's frame (y-up metres) and publish.
      Frame& frame = latest_.writeBuffer();
      for (auto& m : frame.markers) m.quality = kiip::MarkerQuality::Bad;
      for (int i = 0; i < count; ++i) {
        const vendor::Marker& v = markers[i];
        if (v.id < 0 || v.id >= 62) continue;  // not in our marker set
        auto& m = frame.markers[static_cast<std::size_t>(v.id)];
        m.position = kiip::Vec3d(v.x, v.z, -v.y) * 0.001;
        m.quality = v.condition < 0 ? kiip::MarkerQuality::Bad : kiip::MarkerQuality::Good;
      }
      frame.count = 62;
      frame.time = time;
      latest_.publish();
    });
    client_.connect();
  }
  ~VendorReader() { client_.disconnect(); }
  VendorReader(VendorReader&&) = delete;  // the SDK holds `this`; build it in place

  /// Kiip's thread: a new frame if the SDK published one since the last poll.
  kiip::ReadResult poll(Frame& frame) noexcept {
    if (latest_.hasNew()) {
      frame = latest_.read();
      return kiip::ReadResult::Frame;
    }
    return client_.finished() ? kiip::ReadResult::End : kiip::ReadResult::NoData;
  }
  [[nodiscard]] std::string_view error() const noexcept { return {}; }

 private:
  kiip::TripleBuffer<Frame> latest_;
  vendor::Client client_;
};

int main() {
  // The reader is not movable (the SDK keeps a pointer to it), so the pipeline builds it in
  // place from no arguments: its default constructor connects.
  kiip::Kiip<kiip::UseReader<VendorReader>, kiip::UseLog<kiip::NullLog>> kiip;
  kiip.start();  // asynchronous: Kiip polls on its own thread
  kiip.findBasePose();
  while (!kiip.hasBasePose()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (!kiip.captureGymMotion(4.0, 60.0).isOk()) return 1;
  while (kiip.getCaptureLength() < 240 || kiip.task() != kiip::Task::None)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (!kiip.processGymMotion().isOk()) return 1;
  while (!kiip.isGymMotionProcessed()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::array<kiip::JointState<double>, 16> joints;
  int frames = 0;
  while (kiip.status().isOk()) {
    if (kiip.getActorJoints(joints)) ++frames;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  kiip.stop();
  std::printf("vendor reader: %d solved frames seen by the host; neck at y = %.3f m\n", frames,
              joints[1].position.y());
  return frames > 10 && joints[1].quality == kiip::Quality::Calculated ? 0 : 1;
}
