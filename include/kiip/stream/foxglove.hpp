// SPDX-License-Identifier: MIT
// The Foxglove WebSocket protocol (foxglove.websocket.v1) pieces `kiip live` publishes with:
// the server's JSON operations (serverInfo, advertise, status), the binary message-data
// header, and the JSON forms of the well-known schemas foxglove.FrameTransforms and
// foxglove.SceneUpdate, written into fixed buffers. Kiip's frame (y up) becomes Foxglove's
// (z up, right-handed, metres) on the way out.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include <Eigen/Geometry>

#include "kiip/stream/json_writer.hpp"

namespace kiip::stream::foxglove {

/// The WebSocket subprotocol a Foxglove client asks for.
inline constexpr std::string_view subprotocol = "foxglove.websocket.v1";

/// Binary opcodes, server to client.
inline constexpr std::uint8_t messageDataOpcode = 0x01;
/// The message-data header: opcode, uint32 subscription id, uint64 receive timestamp (ns),
/// little-endian, then the payload.
inline constexpr std::size_t messageDataHeaderSize = 13;

/// One advertised channel.
struct Channel {
  std::uint32_t id = 0;
  std::string_view topic{};
  std::string_view encoding = "json";
  std::string_view schemaName{};
  std::string_view schema{};  ///< a JSON Schema (schemaEncoding "jsonschema")
  std::string_view schemaEncoding = "jsonschema";
};

/// Writes the message-data header into `out` (13 bytes).
inline void writeMessageDataHeader(std::span<char, messageDataHeaderSize> out,
                                   std::uint32_t subscription, std::uint64_t timestamp_ns) noexcept {
  out[0] = static_cast<char>(messageDataOpcode);
  for (int i = 0; i < 4; ++i) out[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xFF);
  for (int i = 0; i < 8; ++i) out[5 + i] = static_cast<char>((timestamp_ns >> (8 * i)) & 0xFF);
}

/// Reads a message-data header; false when `in` is short or not message data.
inline bool readMessageDataHeader(std::span<const char> in, std::uint32_t& subscription,
                                  std::uint64_t& timestamp_ns) noexcept {
  if (in.size() < messageDataHeaderSize || static_cast<std::uint8_t>(in[0]) != messageDataOpcode)
    return false;
  subscription = 0;
  timestamp_ns = 0;
  for (int i = 3; i >= 0; --i)
    subscription = (subscription << 8) | static_cast<unsigned char>(in[1 + i]);
  for (int i = 7; i >= 0; --i)
    timestamp_ns = (timestamp_ns << 8) | static_cast<unsigned char>(in[5 + i]);
  return true;
}

/// {"op":"serverInfo",...}: no optional capabilities, JSON encoding only.
inline void writeServerInfo(JsonWriter& w, std::string_view name, std::string_view session) noexcept {
  w.beginObject();
  w.member("op", "serverInfo");
  w.member("name", name);
  w.key("capabilities");
  w.beginArray();
  w.endArray();
  w.key("supportedEncodings");
  w.beginArray();
  w.value("json");
  w.endArray();
  w.key("metadata");
  w.beginObject();
  w.endObject();
  w.member("sessionId", session);
  w.endObject();
}

/// {"op":"advertise","channels":[...]}.
inline void writeAdvertise(JsonWriter& w, std::span<const Channel> channels) noexcept {
  w.beginObject();
  w.member("op", "advertise");
  w.key("channels");
  w.beginArray();
  for (const Channel& c : channels) {
    w.beginObject();
    w.member("id", static_cast<std::uint64_t>(c.id));
    w.member("topic", c.topic);
    w.member("encoding", c.encoding);
    w.member("schemaName", c.schemaName);
    w.member("schema", c.schema);
    w.member("schemaEncoding", c.schemaEncoding);
    w.endObject();
  }
  w.endArray();
  w.endObject();
}

/// {"op":"status","level":L,"message":M}: level 0 info, 1 warning, 2 error.
inline void writeStatus(JsonWriter& w, int level, std::string_view message) noexcept {
  w.beginObject();
  w.member("op", "status");
  w.member("level", level);
  w.member("message", message);
  w.endObject();
}

// ---- coordinates ----

/// Kiip (x, y up, z) to Foxglove (x, y, z up): a rotation of +90 degrees about x,
/// (x, y, z) -> (x, -z, y). It is also the inverse of how Kiip reads a z-up C3D file, so a
/// z-up take's joints come out in the file's own axes.
template <class S>
Eigen::Vector3d toFoxglove(const Eigen::Matrix<S, 3, 1>& p) noexcept {
  return {double(p.x()), -double(p.z()), double(p.y())};
}
template <class S>
Eigen::Quaterniond toFoxglove(const Eigen::Quaternion<S>& q) noexcept {
  // C q C^-1 with C = +90 deg about x: the vector part is rotated like a point.
  const Eigen::Vector3d v = toFoxglove(Eigen::Matrix<S, 3, 1>(q.x(), q.y(), q.z()));
  return Eigen::Quaterniond(double(q.w()), v.x(), v.y(), v.z());
}

// ---- schema pieces ----

inline void writeTime(JsonWriter& w, std::uint64_t ns) noexcept {
  w.beginObject();
  w.member("sec", ns / 1000000000u);
  w.member("nsec", ns % 1000000000u);
  w.endObject();
}
inline void writeVector3(JsonWriter& w, const Eigen::Vector3d& v) noexcept {
  w.beginObject();
  w.member("x", v.x());
  w.member("y", v.y());
  w.member("z", v.z());
  w.endObject();
}
inline void writeQuaternion(JsonWriter& w, const Eigen::Quaterniond& q) noexcept {
  w.beginObject();
  w.member("x", q.x());
  w.member("y", q.y());
  w.member("z", q.z());
  w.member("w", q.w());
  w.endObject();
}
inline void writePose(JsonWriter& w, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) noexcept {
  w.beginObject();
  w.key("position");
  writeVector3(w, p);
  w.key("orientation");
  writeQuaternion(w, q);
  w.endObject();
}
struct Color {
  double r = 1, g = 1, b = 1, a = 1;
};
inline void writeColor(JsonWriter& w, const Color& c) noexcept {
  w.beginObject();
  w.member("r", c.r);
  w.member("g", c.g);
  w.member("b", c.b);
  w.member("a", c.a);
  w.endObject();
}

/// One foxglove.FrameTransform (an element of FrameTransforms.transforms).
inline void writeFrameTransform(JsonWriter& w, std::uint64_t ns, std::string_view parent,
                                std::string_view child, const Eigen::Vector3d& translation,
                                const Eigen::Quaterniond& rotation) noexcept {
  w.beginObject();
  w.key("timestamp");
  writeTime(w, ns);
  w.member("parent_frame_id", parent);
  w.member("child_frame_id", child);
  w.key("translation");
  writeVector3(w, translation);
  w.key("rotation");
  writeQuaternion(w, rotation);
  w.endObject();
}

/// A foxglove.SceneEntity written piece by piece: begin, then each primitive array at most
/// once (beginSpheres ... endPrimitives), then end(), which writes the arrays not given as
/// empty ones so that every field of the schema is there.
class SceneEntityWriter {
 public:
  enum Kind : std::uint8_t { Arrows, Cubes, Spheres, Cylinders, Lines, Triangles, Texts, Models };
  static constexpr std::array<std::string_view, 8> names{"arrows", "cubes",     "spheres",
                                                         "cylinders", "lines", "triangles",
                                                         "texts",  "models"};

  SceneEntityWriter(JsonWriter& w, std::uint64_t ns, std::string_view frame_id,
                    std::string_view id) noexcept
      : w_(w) {
    w_.beginObject();
    w_.key("timestamp");
    writeTime(w_, ns);
    w_.member("frame_id", frame_id);
    w_.member("id", id);
    w_.key("lifetime");
    writeTime(w_, 0);
    w_.member("frame_locked", false);
    w_.key("metadata");
    w_.beginArray();
    w_.endArray();
  }

  /// Opens the array of one primitive kind; write its elements with the functions below.
  void begin(Kind kind) noexcept {
    given_[kind] = true;
    w_.key(names[kind]);
    w_.beginArray();
  }
  void endPrimitives() noexcept { w_.endArray(); }

  /// A sphere (inside begin(Spheres)): centre, diameter, colour.
  void sphere(const Eigen::Vector3d& centre, double diameter, const Color& color) noexcept {
    w_.beginObject();
    w_.key("pose");
    writePose(w_, centre, Eigen::Quaterniond::Identity());
    w_.key("size");
    writeVector3(w_, Eigen::Vector3d::Constant(diameter));
    w_.key("color");
    writeColor(w_, color);
    w_.endObject();
  }

  /// A line primitive (inside begin(Lines)): type 0 strip, 1 loop, 2 list; points follow
  /// with point(), then endLine().
  void beginLine(int type, double thickness, const Color& color) noexcept {
    w_.beginObject();
    w_.member("type", type);
    w_.key("pose");
    writePose(w_, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
    w_.member("thickness", thickness);
    w_.member("scale_invariant", false);
    w_.key("color");
    writeColor(w_, color);
    w_.key("colors");
    w_.beginArray();
    w_.endArray();
    w_.key("indices");
    w_.beginArray();
    w_.endArray();
    w_.key("points");
    w_.beginArray();
  }
  void point(const Eigen::Vector3d& p) noexcept { writeVector3(w_, p); }
  void endLine() noexcept {
    w_.endArray();
    w_.endObject();
  }

  void end() noexcept {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (!given_[k]) {
        w_.key(names[k]);
        w_.beginArray();
        w_.endArray();
      }
    w_.endObject();
  }

 private:
  JsonWriter& w_;
  std::array<bool, 8> given_{};
};

/// The JSON Schemas advertised with the channels: enough for a generic client to know the
/// shape; Foxglove's panels recognise the schema by its name.
inline constexpr std::string_view frameTransformsSchema =
    R"({"type":"object","properties":{"transforms":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object"},"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":{"type":"object"},"rotation":{"type":"object"}}}}}})";
inline constexpr std::string_view sceneUpdateSchema =
    R"({"type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array"}}})";

}  // namespace kiip::stream::foxglove
