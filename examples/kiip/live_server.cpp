// SPDX-License-Identifier: MIT
// The publishing side of `kiip live` (live.hpp's Server): one thread with a Boost.Asio
// io_context serving HTTP (the page, three.js) and the Foxglove WebSocket protocol on one
// port (Boost.Beast), and sending VMC bundles over UDP. It drains the solve thread's queue,
// encodes each frame once per channel (kiip/stream), and queues it per client; a client
// whose queue is full skips frames, and one whose writes stall is dropped, so no client can
// hold up the solve or the others. Client JSON (subscribe, unsubscribe, kiip.calibrate) is
// parsed with nlohmann::json, off the frame path.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <utility>  // before Asio: Boost 1.74 uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <kiip/config.hpp>
#include <kiip/stream/foxglove.hpp>
#include <kiip/stream/json_writer.hpp>
#include <kiip/stream/osc.hpp>
#include <kiip/stream/vmc.hpp>

#include "live.hpp"

namespace kiip::cli::live {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using udp = asio::ip::udp;
namespace fox = kiip::stream::foxglove;
namespace vmc = kiip::stream::vmc;
namespace osc = kiip::stream::osc;
using kiip::stream::JsonWriter;

namespace {

std::int64_t steadyNs() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

enum ChannelId : std::uint32_t {
  ChMarkers = 1,
  ChActorSkeleton,
  ChActorJoints,
  ChActorLimbs,
  ChCharacterBones,
  ChCharacterSkeleton,
  ChStatus,
  ChannelEnd
};
constexpr std::size_t channelCount = ChannelEnd;

constexpr std::string_view statusSchema =
    R"({"type":"object","properties":{"frame":{"type":"integer"},"phase":{"type":"string"},"residualMm":{"type":"array"},"latencyMs":{"type":"number"},"report":{"type":"string"}}})";

const std::array<fox::Channel, channelCount - 1> channels{{
    {ChMarkers, "/markers", "json", "foxglove.SceneUpdate", fox::sceneUpdateSchema, "jsonschema"},
    {ChActorSkeleton, "/actor/skeleton", "json", "foxglove.SceneUpdate", fox::sceneUpdateSchema, "jsonschema"},
    {ChActorJoints, "/actor/joints", "json", "foxglove.FrameTransforms", fox::frameTransformsSchema, "jsonschema"},
    {ChActorLimbs, "/actor/limbs", "json", "foxglove.FrameTransforms", fox::frameTransformsSchema, "jsonschema"},
    {ChCharacterBones, "/character/bones", "json", "foxglove.FrameTransforms", fox::frameTransformsSchema, "jsonschema"},
    {ChCharacterSkeleton, "/character/skeleton", "json", "foxglove.SceneUpdate", fox::sceneUpdateSchema, "jsonschema"},
    {ChStatus, "/kiip/status", "json", "kiip.Status", statusSchema, "jsonschema"},
}};

/// Where the character stands beside the actor in Foxglove's world (metres, +x).
const Eigen::Vector3d characterBeside(1.2, 0.0, 0.0);

constexpr std::size_t clientQueue = 64;       // messages waiting per client
constexpr std::size_t payloadCapacity = 1 << 18;

/// A percentile of `samples` (ns), in ms; sorts a copy into `scratch`.
double percentileMs(const std::vector<std::uint32_t>& samples, std::vector<std::uint32_t>& scratch,
                    double q) {
  if (samples.empty()) return 0.0;
  scratch.assign(samples.begin(), samples.end());
  const auto k = static_cast<std::size_t>(q * double(scratch.size() - 1) + 0.5);
  std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(k), scratch.end());
  return double(scratch[k]) * 1e-6;
}

std::string contentType(const std::string& name) {
  const auto ends = [&](std::string_view e) {
    return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css";
  if (ends(".png")) return "image/png";
  return "application/octet-stream";
}

}  // namespace

/// One WebSocket client.
struct Client : std::enable_shared_from_this<Client> {
  struct Out {
    std::vector<char> data;
    std::size_t size = 0;
    bool binary = true;
    std::int64_t inNs = 0;  ///< >0 on a frame's last message: its latency is recorded
  };

  Client(tcp::socket socket, Server::Impl& owner, int number)
      : ws(std::move(socket)), server(owner), id(number) {
    subscription.fill(-1);
    for (Out& o : queue) o.data.reserve(payloadCapacity);
  }

  websocket::stream<beast::tcp_stream> ws;
  Server::Impl& server;
  int id;
  std::string peer;
  beast::flat_buffer readBuffer;
  std::array<std::int64_t, channelCount> subscription{};
  std::array<Out, clientQueue> queue;
  std::size_t head = 0, count = 0;
  bool writing = false, open = true;
  std::int64_t writeStartNs = 0;
  std::uint64_t skipped = 0, skippedSinceLog = 0;

  bool push(std::span<const char> data, bool binary, std::int64_t in_ns) {
    if (count >= clientQueue) return false;
    Out& o = queue[(head + count) % clientQueue];
    o.data.assign(data.begin(), data.end());  // within the reserve: no allocation
    o.size = data.size();
    o.binary = binary;
    o.inNs = in_ns;
    ++count;
    return true;
  }
  void pushText(std::string_view text) { push(std::span<const char>(text.data(), text.size()), false, 0); }
  void flush();
  void read();
  void close(const char* why);
};

struct Server::Impl {
  Impl(ServerOptions o, Shared& s, PublishQueue& q) : options(std::move(o)), shared(s), queue(q) {
    for (auto& p : payload) p.resize(payloadCapacity);
    osc_buffer.resize(1 << 16);
    wsSamples.reserve(1u << 22);
    vmcSamples.reserve(1u << 21);
    window.reserve(1u << 16);
    scratch.reserve(1u << 22);
  }

  ServerOptions options;
  Shared& shared;
  PublishQueue& queue;
  asio::io_context io;
  std::optional<tcp::acceptor> acceptor;
  std::optional<udp::socket> vmcSocket;
  udp::endpoint vmcTarget;
  std::thread thread;
  std::atomic<bool> stopping{false};
  std::map<std::string, std::string> files;
  std::vector<std::shared_ptr<Client>> clients;
  int nextClient = 1;
  std::uint16_t boundPort = 0;

  std::array<std::vector<char>, channelCount> payload;  // 13-byte header room + JSON
  std::array<std::size_t, channelCount> payloadSize{};
  std::vector<char> osc_buffer;
  std::int64_t lastStatusNs = 0;
  std::uint32_t lastReportGeneration = ~0u;
  std::string reportJson;  // the report and status text, JSON-escaped once per calibration

  // VMC: each humanoid bone's joint and its humanoid parent joint.
  struct HumanBone {
    std::string_view name;
    int joint = -1;
    int parent = -1;  ///< the nearest ancestor that is a humanoid bone, or -1 (root)
  };
  std::vector<HumanBone> humanBones;

  // Latencies (ns): every frame out, and the last second's window for the status line.
  std::vector<std::uint32_t> wsSamples, vmcSamples, window, scratch;
  std::uint64_t wsMessages = 0, vmcBundles = 0, vmcErrors = 0;
  float lastLatencyMs = 0.f;
  std::int64_t lastSecondNs = 0;

  void record(std::vector<std::uint32_t>& to, std::int64_t in_ns, std::int64_t out_ns) {
    const auto ns = static_cast<std::uint32_t>(std::clamp<std::int64_t>(out_ns - in_ns, 0, 4'000'000'000));
    if (to.size() < to.capacity()) to.push_back(ns);
    if (window.size() < window.capacity()) window.push_back(ns);
    lastLatencyMs = float(ns * 1e-6);
  }

  void loadWeb() {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (options.webDir.empty() || !fs::is_directory(options.webDir, ec)) {
      std::fprintf(stderr, "kiip live: no page to serve: web directory '%s' not found (--web-dir)\n",
                   options.webDir.c_str());
      return;
    }
    for (const auto& entry : fs::directory_iterator(options.webDir, ec)) {
      if (!entry.is_regular_file(ec) || entry.file_size(ec) > (16u << 20)) continue;
      std::ifstream f(entry.path(), std::ios::binary);
      std::ostringstream text;
      text << f.rdbuf();
      files[entry.path().filename().string()] = text.str();
    }
    if (!files.contains("three.module.js"))
      std::fprintf(stderr,
                   "kiip live: the page needs three.js, not found in '%s' (npm ci --prefix tests/live, "
                   "then rebuild)\n",
                   options.webDir.c_str());
  }

  void setUpVmcBones() {
    if (options.character == nullptr) return;
    const retarget::Character& c = *options.character;
    std::vector<int> humanOf(c.size(), -1);
    std::vector<bool> used(skeletonRoleCount, false);
    for (std::size_t j = 0; j < c.size(); ++j) {
      const SkeletonRole role = c.joints[j].role;
      const auto name = vmc::humanBoneName(role);
      if (!name || used[static_cast<std::size_t>(role)]) continue;  // a chain's first joint only
      used[static_cast<std::size_t>(role)] = true;
      humanOf[j] = static_cast<int>(humanBones.size());
      HumanBone b;
      b.name = *name;
      b.joint = static_cast<int>(j);
      for (int p = c.joints[j].parent; p >= 0; p = c.joints[static_cast<std::size_t>(p)].parent)
        if (humanOf[static_cast<std::size_t>(p)] >= 0) {
          b.parent = p;
          break;
        }
      humanBones.push_back(b);
    }
  }

  // ---- accepting and HTTP ----

  void accept() {
    acceptor->async_accept([this](boost::system::error_code ec, tcp::socket socket) {
      if (ec == asio::error::operation_aborted || stopping.load()) return;
      if (!ec) onConnection(std::move(socket));
      accept();
    });
  }

  struct HttpSession : std::enable_shared_from_this<HttpSession> {
    HttpSession(tcp::socket s, Impl& i) : stream(std::move(s)), impl(i) {}
    beast::tcp_stream stream;
    Impl& impl;
    beast::flat_buffer buffer;
    http::request<http::string_body> request;
    http::response<http::string_body> response;

    void start() {
      stream.expires_after(std::chrono::seconds(10));
      http::async_read(stream, buffer, request,
                       [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
                         if (!ec) self->onRequest();
                       });
    }
    void onRequest() {
      if (websocket::is_upgrade(request)) {
        impl.upgrade(stream.release_socket(), std::move(request));
        return;
      }
      std::string target(request.target());
      if (const auto q = target.find('?'); q != std::string::npos) target.resize(q);
      std::string name = target == "/" ? "index.html" : target.substr(1);
      const auto file = name.find('/') == std::string::npos ? impl.files.find(name) : impl.files.end();
      response.version(request.version());
      response.keep_alive(false);
      response.set(http::field::server, "kiip live");
      if (request.method() != http::verb::get && request.method() != http::verb::head) {
        response.result(http::status::method_not_allowed);
        response.body() = "GET only\n";
      } else if (name == "favicon.ico") {
        response.result(http::status::no_content);
      } else if (file == impl.files.end()) {
        response.result(http::status::not_found);
        response.set(http::field::content_type, "text/plain");
        response.body() = "not found: " + target + "\n";
      } else {
        response.result(http::status::ok);
        response.set(http::field::content_type, contentType(name));
        response.set(http::field::cache_control, "no-cache");
        response.body() = file->second;
      }
      response.prepare_payload();
      http::async_write(stream, response, [self = shared_from_this()](boost::system::error_code, std::size_t) {
        boost::system::error_code ignored;
        self->stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
      });
    }
  };

  void onConnection(tcp::socket socket) {
    boost::system::error_code ec;
    socket.set_option(tcp::no_delay(true), ec);
    std::make_shared<HttpSession>(std::move(socket), *this)->start();
  }

  void upgrade(tcp::socket socket, http::request<http::string_body> request) {
    auto client = std::make_shared<Client>(std::move(socket), *this, nextClient++);
    boost::system::error_code ec;
    const auto remote = beast::get_lowest_layer(client->ws).socket().remote_endpoint(ec);
    client->peer = ec ? std::string("?") : remote.address().to_string() + ":" + std::to_string(remote.port());
    const std::string protocols(request[http::field::sec_websocket_protocol]);
    const bool foxglove = protocols.find(fox::subprotocol) != std::string::npos;
    client->ws.set_option(websocket::stream_base::decorator([foxglove](websocket::response_type& r) {
      r.set(http::field::server, "kiip live");
      if (foxglove) r.set(http::field::sec_websocket_protocol, std::string(fox::subprotocol));
    }));
    client->ws.write_buffer_bytes(1 << 16);
    client->ws.async_accept(request, [this, client](boost::system::error_code e) {
      if (e) return;
      clients.push_back(client);
      shared.clients.store(static_cast<int>(clients.size()));
      std::fprintf(stderr, "kiip live: ws client %d connected from %s (%zu clients)\n", client->id,
                   client->peer.c_str(), clients.size());
      std::array<char, 4096> text{};
      JsonWriter w(text);
      fox::writeServerInfo(w, "kiip live", "kiip");
      client->pushText(w.text());
      w.clear();
      fox::writeAdvertise(w, channels);
      client->pushText(w.text());
      client->flush();
      client->read();
    });
  }

  void onClientText(Client& c, std::string_view text) {
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      std::fprintf(stderr, "kiip live: ws client %d sent a message that is not a protocol operation (ignored)\n", c.id);
      return;
    }
    const std::string op = j["op"].get<std::string>();
    if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
      for (const auto& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") ||
            !s["id"].is_number_integer() || !s["channelId"].is_number_integer())
          continue;
        const auto channel = s["channelId"].get<std::int64_t>();
        if (channel <= 0 || channel >= static_cast<std::int64_t>(channelCount)) continue;
        c.subscription[static_cast<std::size_t>(channel)] = s["id"].get<std::int64_t>();
      }
    } else if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
      for (const auto& id : j["subscriptionIds"]) {
        if (!id.is_number_integer()) continue;
        for (auto& s : c.subscription)
          if (s == id.get<std::int64_t>()) s = -1;
      }
      countSubscribed();
      countSubscribed();
    } else if (op == "kiip.calibrate") {
      double seconds = 10.0;
      if (j.contains("seconds") && j["seconds"].is_number()) seconds = j["seconds"].get<double>();
      seconds = std::clamp(seconds, 1.0, 60.0);
      shared.calibrateSeconds.store(seconds);
      shared.calibrateRequest.store(true);
      std::fprintf(stderr, "kiip live: ws client %d asked for a calibration (%.0f s of gym from the next base pose)\n",
                   c.id, seconds);
    }
  }

  void countSubscribed() {
    int n = 0;
    for (const auto& c : clients)
      n += std::any_of(c->subscription.begin(), c->subscription.end(), [](auto s) { return s >= 0; }) ? 1 : 0;
    shared.subscribedClients.store(n);
  }

  void removeClient(Client& c, const char* why) {
    const auto it = std::find_if(clients.begin(), clients.end(), [&](const auto& p) { return p.get() == &c; });
    if (it == clients.end()) return;
    std::fprintf(stderr, "kiip live: ws client %d %s (%zu clients left)\n", c.id, why, clients.size() - 1);
    const auto keep = *it;  // alive until its handlers have run
    clients.erase(it);
    shared.clients.store(static_cast<int>(clients.size()));
    countSubscribed();
    boost::system::error_code ec;
    beast::get_lowest_layer(keep->ws).socket().close(ec);
  }

  // ---- encoding ----

  bool anySubscriber(std::size_t channel) const {
    for (const auto& c : clients)
      if (c->subscription[channel] >= 0) return true;
    return false;
  }

  JsonWriter writerFor(std::size_t channel) {
    return JsonWriter(std::span<char>(payload[channel].data() + fox::messageDataHeaderSize,
                                      payload[channel].size() - fox::messageDataHeaderSize));
  }
  void finish(std::size_t channel, const JsonWriter& w) {
    payloadSize[channel] = w.ok() ? fox::messageDataHeaderSize + w.size() : 0;
  }

  static Eigen::Vector3d fx(const Vec3d& p) { return fox::toFoxglove(p); }

  void encodeMarkers(const LiveFrame& f, std::uint64_t ns) {
    JsonWriter w = writerFor(ChMarkers);
    w.beginObject();
    w.key("deletions");
    w.beginArray();
    w.endArray();
    w.key("entities");
    w.beginArray();
    {
      fox::SceneEntityWriter e(w, ns, "world", "markers");
      e.begin(fox::SceneEntityWriter::Spheres);
      for (std::size_t m = 0; m < M; ++m) {
        const Marker<double>& marker = f.markers.markers[m];
        if (!marker.visible()) continue;
        const float r = f.markerResidual[m];
        // Quality: fitted within 2 mm green, 5 mm yellow, beyond red; unfitted light blue.
        fox::Color c{0.55, 0.75, 1.0, 1.0};
        if (r >= 0.f) c = r < 0.002f ? fox::Color{0.2, 0.85, 0.3, 1} : r < 0.005f ? fox::Color{0.95, 0.8, 0.2, 1}
                                                                                  : fox::Color{0.95, 0.25, 0.2, 1};
        e.sphere(fx(marker.position), 0.018, c);
      }
      e.endPrimitives();
      e.end();
    }
    w.endArray();
    w.endObject();
    finish(ChMarkers, w);
  }

  static Vec3d limbOrigin(const ActorPose<double, Topology>& pose, std::size_t l, bool& ok) {
    const int pj = Traits::proximalJoint[l];
    if (pj >= 0) {
      ok = pose.joints[static_cast<std::size_t>(pj)].quality == Quality::Calculated;
      return pose.joints[static_cast<std::size_t>(pj)].position;
    }
    Vec3d sum = Vec3d::Zero();
    int n = 0;
    for (std::size_t j = 0; j < J; ++j)
      if (Traits::jointParent[j] == static_cast<int>(l) && pose.joints[j].quality == Quality::Calculated) {
        sum += pose.joints[j].position;
        ++n;
      }
    ok = n > 0;
    return n > 0 ? Vec3d(sum / n) : sum;
  }

  void encodeActorSkeleton(const LiveFrame& f, std::uint64_t ns) {
    const auto& pose = f.pose;
    JsonWriter w = writerFor(ChActorSkeleton);
    w.beginObject();
    w.key("deletions");
    w.beginArray();
    w.endArray();
    w.key("entities");
    w.beginArray();
    {
      fox::SceneEntityWriter e(w, ns, "world", "actor");
      e.begin(fox::SceneEntityWriter::Spheres);
      for (std::size_t j = 0; j < J; ++j)
        if (pose.joints[j].quality == Quality::Calculated)
          e.sphere(fx(pose.joints[j].position), 0.035, {1.0, 0.55, 0.1, 1});
      e.endPrimitives();
      e.begin(fox::SceneEntityWriter::Lines);
      e.beginLine(2, 0.012, {0.9, 0.9, 0.95, 1});
      for (std::size_t j = 0; j < J; ++j) {
        if (pose.joints[j].quality != Quality::Calculated) continue;
        bool ok = false;
        const Vec3d from = limbOrigin(pose, static_cast<std::size_t>(Traits::jointParent[j]), ok);
        if (!ok) continue;
        e.point(fx(from));
        e.point(fx(pose.joints[j].position));
      }
      e.endLine();
      e.endPrimitives();
      e.end();
    }
    w.endArray();
    w.endObject();
    finish(ChActorSkeleton, w);
  }

  void encodeActorJoints(const LiveFrame& f, std::uint64_t ns) {
    const auto& pose = f.pose;
    JsonWriter w = writerFor(ChActorJoints);
    w.beginObject();
    w.key("transforms");
    w.beginArray();
    char child[64];
    for (std::size_t j = 0; j < J; ++j) {
      if (pose.joints[j].quality != Quality::Calculated) continue;
      const auto& limb = pose.limbs[static_cast<std::size_t>(Traits::jointChild[j])];
      const Eigen::Quaterniond q = limb.quality == Quality::Calculated
                                       ? Eigen::Quaterniond(limb.worldOrientation)
                                       : Eigen::Quaterniond::Identity();
      const std::string_view name = Traits::jointName(j);
      std::snprintf(child, sizeof child, "actor/%.*s", static_cast<int>(name.size()), name.data());
      fox::writeFrameTransform(w, ns, "world", child, fx(pose.joints[j].position), fox::toFoxglove(q));
    }
    w.endArray();
    w.endObject();
    finish(ChActorJoints, w);
  }

  void encodeActorLimbs(const LiveFrame& f, std::uint64_t ns) {
    const auto& pose = f.pose;
    JsonWriter w = writerFor(ChActorLimbs);
    w.beginObject();
    w.key("transforms");
    w.beginArray();
    char child[64];
    for (std::size_t l = 0; l < L; ++l) {
      if (pose.limbs[l].quality != Quality::Calculated) continue;
      bool ok = false;
      const Vec3d origin = limbOrigin(pose, l, ok);
      if (!ok) continue;
      const std::string_view name = Traits::limbName(l);
      std::snprintf(child, sizeof child, "actor/limb/%.*s", static_cast<int>(name.size()), name.data());
      fox::writeFrameTransform(w, ns, "world", child, fx(origin),
                               fox::toFoxglove(Eigen::Quaterniond(pose.limbs[l].worldOrientation)));
    }
    w.endArray();
    w.endObject();
    finish(ChActorLimbs, w);
  }

  void encodeCharacterBones(const LiveFrame& f, std::uint64_t ns) {
    const retarget::Character& c = *options.character;
    const auto& p = f.character;
    const double to_m = 1.0 / f.characterScale;
    JsonWriter w = writerFor(ChCharacterBones);
    w.beginObject();
    w.key("transforms");
    w.beginArray();
    char parent[96], child[96];
    for (std::size_t j = 0; j < c.size() && j < p.size(); ++j) {
      const int pj = c.joints[j].parent;
      std::snprintf(child, sizeof child, "character/%s", c.joints[j].name.c_str());
      if (pj < 0) {
        fox::writeFrameTransform(w, ns, "world", child, fx(Vec3d(p.worldPosition[j] * to_m)) + characterBeside,
                                 fox::toFoxglove(Eigen::Quaterniond(p.worldRotation[j])));
      } else {
        std::snprintf(parent, sizeof parent, "character/%s", c.joints[static_cast<std::size_t>(pj)].name.c_str());
        fox::writeFrameTransform(w, ns, parent, child, fx(Vec3d(p.localTranslation[j] * to_m)),
                                 fox::toFoxglove(Eigen::Quaterniond(p.localRotation[j])));
      }
    }
    w.endArray();
    w.endObject();
    finish(ChCharacterBones, w);
  }

  void encodeCharacterSkeleton(const LiveFrame& f, std::uint64_t ns) {
    const retarget::Character& c = *options.character;
    const auto& p = f.character;
    const double to_m = 1.0 / f.characterScale;
    JsonWriter w = writerFor(ChCharacterSkeleton);
    w.beginObject();
    w.key("deletions");
    w.beginArray();
    w.endArray();
    w.key("entities");
    w.beginArray();
    {
      fox::SceneEntityWriter e(w, ns, "world", "character");
      e.begin(fox::SceneEntityWriter::Spheres);
      for (std::size_t j = 0; j < c.size() && j < p.size(); ++j)
        e.sphere(fx(Vec3d(p.worldPosition[j] * to_m)) + characterBeside, 0.025,
                 p.quality[j] == Quality::Calculated ? fox::Color{0.7, 0.4, 1.0, 1} : fox::Color{0.5, 0.5, 0.5, 1});
      e.endPrimitives();
      e.begin(fox::SceneEntityWriter::Lines);
      e.beginLine(2, 0.01, {0.75, 0.6, 1.0, 1});
      for (std::size_t j = 1; j < c.size() && j < p.size(); ++j) {
        const auto pj = static_cast<std::size_t>(c.joints[j].parent);
        e.point(fx(Vec3d(p.worldPosition[pj] * to_m)) + characterBeside);
        e.point(fx(Vec3d(p.worldPosition[j] * to_m)) + characterBeside);
      }
      e.endLine();
      e.endPrimitives();
      e.end();
    }
    w.endArray();
    w.endObject();
    finish(ChCharacterSkeleton, w);
  }

  void encodeStatus(const LiveFrame& f, std::uint64_t) {
    if (const std::uint32_t g = shared.reportGeneration.load(std::memory_order_acquire); g != lastReportGeneration) {
      lastReportGeneration = g;
      std::string status, report;
      {
        const std::lock_guard<std::mutex> lock(shared.reportMutex);
        status = shared.statusText;
        report = shared.reportText;
      }
      std::vector<char> buffer(status.size() * 6 + report.size() * 6 + 64);
      JsonWriter w(buffer);
      w.beginObject();
      w.member("status", status);
      w.member("report", report);
      w.endObject();
      reportJson.assign(w.text().substr(1, w.size() - 2));  // the members, without braces
    }
    JsonWriter w = writerFor(ChStatus);
    w.beginObject();
    w.member("frame", f.sourceFrame);
    w.member("sequence", f.sequence);
    w.member("time", f.markers.time);
    w.member("phase", phaseName(f.phase));
    w.member("gymProgress", double(f.gymProgress));
    w.member("calibration", f.calibration);
    w.member("solved", f.solved);
    w.member("latencyMs", double(lastLatencyMs));
    w.member("p50Ms", double(shared.latencyP50Ms.load()));
    w.member("p99Ms", double(shared.latencyP99Ms.load()));
    w.member("clients", shared.clients.load());
    w.member("dropped", shared.framesDropped.load());
    w.member("skipped", shared.framesSkipped.load());
    w.member("source", options.rateText);
    w.member("senderState", shared.senderState.load());
    w.member("garbagePackets", shared.garbagePackets.load());
    w.key("joints");
    w.beginArray();
    for (std::size_t j = 0; j < J; ++j) w.value(Traits::jointName(j));
    w.endArray();
    w.key("residualMm");
    w.beginArray();
    for (std::size_t j = 0; j < J; ++j) {
      const auto& a = f.pose.limbs[static_cast<std::size_t>(Traits::jointParent[j])];
      const auto& b = f.pose.limbs[static_cast<std::size_t>(Traits::jointChild[j])];
      if (!f.solved || f.pose.joints[j].quality != Quality::Calculated) {
        w.null();
        continue;
      }
      double r = 0;
      if (a.quality == Quality::Calculated) r = std::max(r, double(a.residual));
      if (b.quality == Quality::Calculated) r = std::max(r, double(b.residual));
      w.value(r * 1000.0);
    }
    w.endArray();
    w.key("markersVisible");
    w.value(f.markers.visibleCount());
    // The report's members, JSON-encoded once per calibration, follow as they are.
    if (!reportJson.empty()) w.rawValue(reportJson);
    w.endObject();
    finish(ChStatus, w);
  }

  void sendVmc(const LiveFrame& f) {
    osc::Writer w(osc_buffer);
    w.beginBundle();
    const vmc::CalibrationState state = f.phase == Phase::Solving ? vmc::CalibrationState::Calibrated
                                        : f.phase == Phase::CapturingGym || f.phase == Phase::Calibrating
                                            ? vmc::CalibrationState::Calibrating
                                            : vmc::CalibrationState::Uncalibrated;
    vmc::writeAvailable(w, f.hasCharacter, state, f.solved && f.pose.calculatedJoints() > 0);
    vmc::writeTime(w, static_cast<float>(f.markers.time));
    if (f.hasCharacter) {
      const auto& p = f.character;
      const double to_m = 1.0 / f.characterScale;
      vmc::writeRoot(w, vmc::toUnity(Vec3d(Vec3d::Zero()), Eigen::Quaterniond::Identity()));
      for (const HumanBone& b : humanBones) {
        const auto j = static_cast<std::size_t>(b.joint);
        Mat3d r = p.worldRotation[j];
        Vec3d t = p.worldPosition[j] * to_m;
        if (b.parent >= 0) {
          const auto pj = static_cast<std::size_t>(b.parent);
          r = p.worldRotation[pj].transpose() * p.worldRotation[j];
          t = p.worldRotation[pj].transpose() * (p.worldPosition[j] - p.worldPosition[pj]) * to_m;
        }
        vmc::writeBone(w, b.name, vmc::toUnity(t, Eigen::Quaterniond(r)));
      }
    }
    w.endBundle();
    if (!w.ok()) return;
    boost::system::error_code ec;
    vmcSocket->send_to(asio::buffer(w.packet().data(), w.size()), vmcTarget, 0, ec);
    if (ec) {
      if (vmcErrors++ == 0)
        std::fprintf(stderr, "kiip live: vmc: sending to %s:%u failed: %s (counting further failures)\n",
                     vmcTarget.address().to_string().c_str(), unsigned(vmcTarget.port()), ec.message().c_str());
      return;
    }
    ++vmcBundles;
    record(vmcSamples, f.inNs, steadyNs());
  }

  void publish(const LiveFrame& f) {
    if (vmcSocket) sendVmc(f);
    if (clients.empty()) return;
    const auto ns = static_cast<std::uint64_t>(std::max(0.0, f.markers.time) * 1e9);
    payloadSize.fill(0);
    if (anySubscriber(ChMarkers)) encodeMarkers(f, ns);
    if (f.solved) {
      if (anySubscriber(ChActorSkeleton)) encodeActorSkeleton(f, ns);
      if (anySubscriber(ChActorJoints)) encodeActorJoints(f, ns);
      if (anySubscriber(ChActorLimbs)) encodeActorLimbs(f, ns);
    }
    if (f.hasCharacter && options.character != nullptr) {
      if (anySubscriber(ChCharacterBones)) encodeCharacterBones(f, ns);
      if (anySubscriber(ChCharacterSkeleton)) encodeCharacterSkeleton(f, ns);
    }
    const std::int64_t now = steadyNs();
    if (anySubscriber(ChStatus) && (now - lastStatusNs > 33'000'000 || f.phase != Phase::Solving)) {
      encodeStatus(f, ns);
      lastStatusNs = now;
    }
    for (const auto& c : clients) {
      std::size_t needed = 0, last = 0;
      for (std::size_t ch = 1; ch < channelCount; ++ch)
        if (payloadSize[ch] > 0 && c->subscription[ch] >= 0) {
          ++needed;
          last = ch;
        }
      if (needed == 0) continue;
      if (c->count + needed > clientQueue) {
        ++c->skipped;
        ++c->skippedSinceLog;
        shared.framesSkipped.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      for (std::size_t ch = 1; ch < channelCount; ++ch) {
        if (payloadSize[ch] == 0 || c->subscription[ch] < 0) continue;
        fox::writeMessageDataHeader(std::span<char, fox::messageDataHeaderSize>(payload[ch].data(), fox::messageDataHeaderSize),
                                    static_cast<std::uint32_t>(c->subscription[ch]), ns);
        c->push(std::span<const char>(payload[ch].data(), payloadSize[ch]), true, ch == last ? f.inNs : 0);
      }
      c->flush();
    }
  }

  void everySecond(std::int64_t now) {
    if (now - lastSecondNs < 1'000'000'000) return;
    lastSecondNs = now;
    shared.latencyP50Ms.store(float(percentileMs(window, scratch, 0.5)));
    shared.latencyP99Ms.store(float(percentileMs(window, scratch, 0.99)));
    window.clear();
    for (const auto& c : clients)
      if (c->skippedSinceLog > 0) {
        std::fprintf(stderr, "kiip live: ws client %d is not keeping up: skipped %llu frames in the last second "
                     "(%llu in all)\n", c->id, static_cast<unsigned long long>(c->skippedSinceLog),
                     static_cast<unsigned long long>(c->skipped));
        c->skippedSinceLog = 0;
      }
  }

  void checkStalls(std::int64_t now) {
    const auto limit = static_cast<std::int64_t>(options.stallSeconds * 1e9);
    for (std::size_t k = 0; k < clients.size();) {
      Client& c = *clients[k];
      if (c.writing && now - c.writeStartNs > limit) {
        char why[160];
        std::snprintf(why, sizeof why, "stopped reading (no write completed for %.1f s, %llu frames skipped): dropped",
                      options.stallSeconds, static_cast<unsigned long long>(c.skipped));
        shared.clientsDropped.fetch_add(1);
        removeClient(c, why);
        continue;
      }
      ++k;
    }
  }

  // The publisher wakes on a 100 us asio timer (a timerfd: microsecond wake-ups) to take
  // frames off the solve thread's queue: the solve thread never signals it (no system call
  // on its path), and io_context::run_for's timeout is rounded up to epoll's milliseconds,
  // which alone kept a frame waiting 0.55 ms (median) before it was encoded.
  static constexpr auto publishTick = std::chrono::microseconds(100);
  std::optional<asio::steady_timer> tick;

  void drainQueue() {
    for (LiveFrame* f = queue.front(); f != nullptr; f = queue.front()) {
      publish(*f);
      queue.pop();
    }
  }

  void onTick() {
    drainQueue();
    const std::int64_t now = steadyNs();
    checkStalls(now);
    everySecond(now);
    if (stopping.load(std::memory_order_acquire)) {
      io.stop();
      return;
    }
    tick->expires_after(publishTick);
    tick->async_wait([this](boost::system::error_code ec) {
      if (!ec) onTick();
    });
  }

  void run() {
    if (options.realtime) {
      std::string why;
      if (!raiseThreadPriority(20, why))
        std::fprintf(stderr, "kiip live: --realtime: the publish thread stays at normal priority: %s\n", why.c_str());
    }
    auto guard = asio::make_work_guard(io);
    tick.emplace(io);
    onTick();
    io.run();
    // Drain what is left, then close.
    io.restart();
    drainQueue();
    io.run_for(std::chrono::milliseconds(100));
    if (acceptor) acceptor->close();
    while (!clients.empty()) removeClient(*clients.back(), "closed: the server stops");
    guard.reset();
    io.run_for(std::chrono::milliseconds(100));
  }
};

void Client::flush() {
  if (writing || count == 0 || !open) return;
  Out& o = queue[head];
  writing = true;
  writeStartNs = steadyNs();
  ws.binary(o.binary);
  ws.async_write(asio::buffer(o.data.data(), o.size),
                 [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
                   self->writing = false;
                   if (ec) {
                     self->close("disconnected");
                     return;
                   }
                   Out& done = self->queue[self->head];
                   ++self->server.wsMessages;
                   if (done.inNs > 0) self->server.record(self->server.wsSamples, done.inNs, steadyNs());
                   self->head = (self->head + 1) % clientQueue;
                   --self->count;
                   self->flush();
                 });
}

void Client::read() {
  ws.async_read(readBuffer, [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
    if (ec) {
      self->close("disconnected");
      return;
    }
    if (self->ws.got_text()) {
      const auto data = self->readBuffer.cdata();
      self->server.onClientText(*self, std::string_view(static_cast<const char*>(data.data()), data.size()));
    }
    self->readBuffer.consume(self->readBuffer.size());
    self->read();
  });
}

void Client::close(const char* why) {
  if (!open) return;
  open = false;
  server.removeClient(*this, why);
}

Server::Server(ServerOptions options, Shared& shared, PublishQueue& queue)
    : impl_(std::make_unique<Impl>(std::move(options), shared, queue)) {}

Server::~Server() { stop(); }

void Server::start() {
  Impl& d = *impl_;
  d.setUpVmcBones();
  if (d.options.ws) {
    d.loadWeb();
    boost::system::error_code ec;
    const auto address = asio::ip::make_address(d.options.wsHost.value_or("0.0.0.0"), ec);
    if (ec) fail(("--ws: '" + *d.options.wsHost + "' is not an IP address").c_str());
    const tcp::endpoint at(address, d.options.wsPort);
    d.acceptor.emplace(d.io);
    d.acceptor->open(at.protocol(), ec);
    if (!ec) d.acceptor->set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) d.acceptor->bind(at, ec);
    if (!ec) d.acceptor->listen(asio::socket_base::max_listen_connections, ec);
    if (ec) fail(("--ws: cannot listen on port " + std::to_string(d.options.wsPort) + ": " + ec.message()).c_str());
    d.boundPort = d.acceptor->local_endpoint().port();
    d.accept();
  }
  if (d.options.vmcHost) {
    udp::resolver resolver(d.io);
    boost::system::error_code ec;
    const auto found = resolver.resolve(udp::v4(), *d.options.vmcHost, std::to_string(d.options.vmcPort), ec);
    if (ec || found.empty()) fail(("--vmc: cannot resolve '" + *d.options.vmcHost + "': " + ec.message()).c_str());
    d.vmcTarget = *found.begin();
    d.vmcSocket.emplace(d.io);
    d.vmcSocket->open(udp::v4(), ec);
    if (!ec) d.vmcSocket->non_blocking(true, ec);
    d.vmcSocket->set_option(asio::socket_base::send_buffer_size(1 << 20), ec);
    d.shared.vmcTargets.store(1);
  }
  d.thread = std::thread([&d] { d.run(); });
}

void Server::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  impl_->stopping.store(true, std::memory_order_release);
  impl_->thread.join();
}

std::uint16_t Server::wsPort() const noexcept { return impl_->boundPort; }

namespace {
LatencySummary summarise(const std::vector<std::uint32_t>& samples) {
  LatencySummary s;
  s.count = samples.size();
  if (samples.empty()) return s;
  std::vector<std::uint32_t> sorted(samples);
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&](double q) { return double(sorted[static_cast<std::size_t>(q * double(sorted.size() - 1) + 0.5)]) * 1e-6; };
  s.p50Ms = at(0.5);
  s.p99Ms = at(0.99);
  s.maxMs = double(sorted.back()) * 1e-6;
  return s;
}
}  // namespace

LatencySummary Server::wsLatency() const { return summarise(impl_->wsSamples); }
LatencySummary Server::vmcLatency() const { return summarise(impl_->vmcSamples); }
std::uint64_t Server::wsMessages() const { return impl_->wsMessages; }
std::uint64_t Server::vmcBundles() const { return impl_->vmcBundles; }

}  // namespace kiip::cli::live
