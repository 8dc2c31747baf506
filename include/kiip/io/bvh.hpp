// SPDX-License-Identifier: MIT
// BVH (Biovision hierarchy) read and write for any skeleton: the joint tree with offsets and
// channel orders, the motion table, forward kinematics, and a builder that writes solved or
// retargeted animation in the form importers (three.js, Blender) actually read.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "kiip/config.hpp"
#include "kiip/core/types.hpp"
#include "kiip/io/detail/text_file.hpp"
#include "kiip/io/detail/text_parse.hpp"

namespace kiip::io {

/// One channel of a BVH joint: a translation along, or a rotation (degrees) about, a parent
/// axis.
enum class BvhChannel : std::uint8_t {
  Xposition,
  Yposition,
  Zposition,
  Xrotation,
  Yrotation,
  Zrotation
};

/// The order of a joint's three rotation channels, as written: ZXY means the channels are
/// "Zrotation Xrotation Yrotation" and the local rotation is Rz * Rx * Ry.
enum class BvhRotationOrder : std::uint8_t { XYZ, XZY, YXZ, YZX, ZXY, ZYX };

constexpr bool isBvhRotation(BvhChannel c) noexcept { return c >= BvhChannel::Xrotation; }
/// 0, 1 or 2 for a channel's axis (x, y, z).
constexpr int bvhAxis(BvhChannel c) noexcept { return static_cast<int>(c) % 3; }

constexpr std::string_view bvhChannelName(BvhChannel c) noexcept {
  constexpr std::string_view names[] = {"Xposition", "Yposition", "Zposition",
                                        "Xrotation", "Yrotation", "Zrotation"};
  return names[static_cast<int>(c)];
}

/// The axes (0 = x, 1 = y, 2 = z) of an order, first applied-to-the-left first.
constexpr std::array<int, 3> bvhOrderAxes(BvhRotationOrder order) noexcept {
  switch (order) {
    case BvhRotationOrder::XYZ: return {0, 1, 2};
    case BvhRotationOrder::XZY: return {0, 2, 1};
    case BvhRotationOrder::YXZ: return {1, 0, 2};
    case BvhRotationOrder::YZX: return {1, 2, 0};
    case BvhRotationOrder::ZXY: return {2, 0, 1};
    case BvhRotationOrder::ZYX: return {2, 1, 0};
  }
  return {2, 0, 1};
}

constexpr std::string_view bvhOrderName(BvhRotationOrder order) noexcept {
  constexpr std::string_view names[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  return names[static_cast<int>(order)];
}

/// A joint of the hierarchy. End Sites are not joints: a joint records its End Site (at
/// most one, which has no channels) in `endSite` / `endOffset`.
struct BvhJoint {
  std::string name;
  int parent = -1;               ///< index in BvhFile::joints; -1 for the root
  Vec3d offset = Vec3d::Zero();  ///< from the parent joint, in the parent's frame, file units
  std::vector<BvhChannel> channels;  ///< in the order written (and applied)
  bool endSite = false;              ///< the joint has an End Site child
  Vec3d endOffset = Vec3d::Zero();   ///< the End Site's offset, in this joint's frame
};

/// A whole BVH file. Class invariant (as parseBvh returns it and encodeBvh requires it):
/// joints[0] is the only root, every other joint's parent has a smaller index, and
/// values.size() == frames * channelCount(). The parser lists joints in file order
/// (depth first), which is also the order of the channels in each motion line.
struct BvhFile {
  std::vector<BvhJoint> joints;
  double frameTime = 0.0;  ///< seconds per frame
  std::size_t frames = 0;
  /// Frame f's value for channel c at values[f * channelCount() + c]; channels are numbered
  /// joint by joint (in `joints` order), each joint's in its `channels` order. Positions in
  /// file units, rotations in degrees.
  std::vector<double> values;

  [[nodiscard]] std::size_t channelCount() const noexcept {
    std::size_t n = 0;
    for (const BvhJoint& j : joints) n += j.channels.size();
    return n;
  }
  /// Index of each joint's first channel within a frame.
  [[nodiscard]] std::vector<std::size_t> channelOffsets() const {
    std::vector<std::size_t> out(joints.size());
    std::size_t at = 0;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      out[j] = at;
      at += joints[j].channels.size();
    }
    return out;
  }
  /// The joint with this name, or -1.
  [[nodiscard]] int findJoint(std::string_view name) const noexcept {
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (joints[j].name == name) return static_cast<int>(j);
    return -1;
  }
  [[nodiscard]] const double* frame(std::size_t f) const noexcept {
    return values.data() + f * channelCount();
  }
};

// ---------------------------------------------------------------------------------------
// Rotations and forward kinematics

/// The rotation by `degrees` about axis 0, 1 or 2, as BVH means it (right-handed).
inline Mat3d bvhAxisRotation(int axis, double degrees) noexcept {
  constexpr double to_radians = 3.14159265358979323846 / 180.0;
  return Eigen::AngleAxisd(degrees * to_radians, Vec3d::Unit(axis)).toRotationMatrix();
}

/// The rotation of three channels in `order`: for ZXY, Rz(d[0]) * Rx(d[1]) * Ry(d[2]).
inline Mat3d bvhRotation(BvhRotationOrder order, const Vec3d& degrees) noexcept {
  const auto axes = bvhOrderAxes(order);
  return bvhAxisRotation(axes[0], degrees[0]) * bvhAxisRotation(axes[1], degrees[1]) *
         bvhAxisRotation(axes[2], degrees[2]);
}

/// Euler angles (degrees, in channel order) with bvhRotation(order, angles) == R.
/// The middle angle lies in [-90, 90] unless `near` is given: then, of the two solutions and
/// their 360-degree turns, the one closest to `near` (the previous frame's angles), so that
/// curves stay continuous. In gimbal lock the third angle is kept at its `near` value (or 0).
/// \pre R is a rotation matrix.
inline Vec3d bvhEulerAngles(const Mat3d& R, BvhRotationOrder order,
                            const Vec3d* near = nullptr) noexcept {
  constexpr double to_degrees = 180.0 / 3.14159265358979323846;
  const auto axes = bvhOrderAxes(order);
  const int i = axes[0], j = axes[1], k = axes[2];
  // Even permutations of (x, y, z) have R(i, k) = sin(b); odd ones -sin(b).
  const double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
  const double sin_b = std::clamp(s * R(i, k), -1.0, 1.0);
  const double cos_b = std::sqrt(std::max(0.0, 1.0 - sin_b * sin_b));
  double a = 0.0, b = std::asin(sin_b), c = 0.0;
  if (cos_b > 1e-9) {
    a = std::atan2(-s * R(j, k), R(k, k));
    c = std::atan2(-s * R(i, j), R(i, i));
  } else {
    // Only a +- c is defined: keep c (at the previous value when known).
    c = near != nullptr ? (*near)[2] / to_degrees : 0.0;
    const Mat3d rest = R * bvhAxisRotation(k, -c * to_degrees) *
                       bvhAxisRotation(j, -b * to_degrees);  // = Ri(a)
    const int p = (i + 1) % 3, q = (i + 2) % 3;
    a = std::atan2(rest(q, p), rest(p, p));
  }
  Vec3d first(a * to_degrees, b * to_degrees, c * to_degrees);
  if (near == nullptr) return first;
  auto closest = [&](Vec3d v) {
    for (int n = 0; n < 3; ++n) v[n] += 360.0 * std::round(((*near)[n] - v[n]) / 360.0);
    return v;
  };
  const Vec3d one = closest(first);
  const Vec3d two = closest(Vec3d(first[0] + 180.0, 180.0 - first[1], first[2] + 180.0));
  return (one - *near).squaredNorm() <= (two - *near).squaredNorm() ? one : two;
}

/// The joint's transform relative to its parent for one frame: translate by offset plus
/// the position channels, then rotate by the rotation channels multiplied in channel order
/// (BVH convention: positions before rotations wherever they are listed; "Zrotation
/// Xrotation Yrotation" is Rz * Rx * Ry). `values` points at the joint's first channel.
inline Eigen::Isometry3d bvhLocalTransform(const BvhJoint& joint, const double* values) noexcept {
  Vec3d position = joint.offset;
  Mat3d rotation = Mat3d::Identity();
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    const BvhChannel channel = joint.channels[c];
    if (isBvhRotation(channel))
      rotation = rotation * bvhAxisRotation(bvhAxis(channel), values[c]);
    else
      position[bvhAxis(channel)] += values[c];
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rotation;
  out.translation() = position;
  return out;
}

/// World transforms (world_T_joint, file units) of every joint at `frame`, into `out`
/// (resized to joints.size()). An End Site sits at out[j] * joints[j].endOffset.
/// \pre the BvhFile invariant. A frame past the end is a kiip::fail.
inline void bvhWorldTransforms(const BvhFile& file, std::size_t frame,
                               std::vector<Eigen::Isometry3d>& out) {
  if (frame >= file.frames)
    fail(("bvhWorldTransforms: frame " + std::to_string(frame) + " of " +
          std::to_string(file.frames))
             .c_str());
  const std::size_t channels = file.channelCount();
  if (file.values.size() != file.frames * channels)
    fail("bvhWorldTransforms: values.size() is not frames * channelCount()");
  out.resize(file.joints.size());
  const double* values = file.values.data() + frame * channels;
  for (std::size_t j = 0; j < file.joints.size(); ++j) {
    const BvhJoint& joint = file.joints[j];
    const Eigen::Isometry3d local = bvhLocalTransform(joint, values);
    values += joint.channels.size();
    if (joint.parent < 0) {
      out[j] = local;
    } else {
      if (static_cast<std::size_t>(joint.parent) >= j)
        fail(("bvhWorldTransforms: joint '" + joint.name + "' comes before its parent").c_str());
      out[j] = out[static_cast<std::size_t>(joint.parent)] * local;
    }
  }
}

/// World transforms of every joint at `frame`; see the overload that fills a vector.
inline std::vector<Eigen::Isometry3d> bvhWorldTransforms(const BvhFile& file, std::size_t frame) {
  std::vector<Eigen::Isometry3d> out;
  bvhWorldTransforms(file, frame, out);
  return out;
}

// ---------------------------------------------------------------------------------------
// Names

/// True for names three.js, Blender and MotionBuilder all take: letters, digits, '_' and
/// '-' only (three.js binds tracks by "name.property", so '.', ':' or a blank break it),
/// and not "ENDSITE" (three.js's name for End Site bones).
inline bool isValidBvhName(std::string_view name) noexcept {
  if (name.empty() || name == "ENDSITE") return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

/// `name` made valid for isValidBvhName: every other character becomes '_'
/// ("mixamorig:Hips" -> "mixamorig_Hips"); an empty name becomes "joint".
inline std::string sanitizeBvhName(std::string_view name) {
  std::string out(name);
  for (char& c : out) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) c = '_';
  }
  if (out.empty()) out = "joint";
  if (out == "ENDSITE") out += '_';
  return out;
}

/// Sanitises every joint name and makes them unique by appending _2, _3, ... to repeats.
inline void sanitizeBvhNames(BvhFile& file) {
  for (std::size_t j = 0; j < file.joints.size(); ++j) {
    const std::string base = sanitizeBvhName(file.joints[j].name);
    std::string name = base;
    for (int n = 2;; ++n) {
      bool taken = false;
      for (std::size_t k = 0; k < j && !taken; ++k) taken = file.joints[k].name == name;
      if (!taken) break;
      name = base + "_" + std::to_string(n);
    }
    file.joints[j].name = std::move(name);
  }
}

// ---------------------------------------------------------------------------------------
// Reading

namespace detail {

/// Whitespace-separated tokens with line numbers (LF, CRLF or lone CR).
class BvhLexer {
 public:
  explicit BvhLexer(std::string_view text) noexcept : text_(text) {}

  /// Skips blanks and line ends; false at the end of the text.
  bool skipBlanks() noexcept {
    while (at_ < text_.size() && isBlank(text_[at_])) {
      const char c = text_[at_++];
      if (c == '\n' || (c == '\r' && (at_ >= text_.size() || text_[at_] != '\n'))) ++line_;
    }
    return at_ < text_.size();
  }
  /// The next token and its line; false at the end of the text. '{' and '}' are tokens of
  /// their own even when glued to others ("}}").
  bool next(std::string_view& token) noexcept {
    if (!skipBlanks()) return false;
    const std::size_t start = at_;
    if (text_[at_] == '{' || text_[at_] == '}')
      ++at_;
    else
      while (at_ < text_.size() && !isBlank(text_[at_]) && text_[at_] != '{' && text_[at_] != '}')
        ++at_;
    token = text_.substr(start, at_ - start);
    token_line_ = line_;
    return true;
  }
  /// The rest of the current line, trimmed, and moves past it (not past its line end).
  std::string_view restOfLine() noexcept {
    const std::size_t start = at_;
    while (at_ < text_.size() && text_[at_] != '\n' && text_[at_] != '\r') ++at_;
    return trim(text_.substr(start, at_ - start));
  }
  /// Moves to the start of the next line; false at the end of the text. Returns the
  /// current line's content (from the current position), untrimmed.
  bool takeLine(std::string_view& line) noexcept {
    if (at_ >= text_.size()) return false;
    const std::size_t start = at_;
    while (at_ < text_.size() && text_[at_] != '\n' && text_[at_] != '\r') ++at_;
    line = text_.substr(start, at_ - start);
    current_line_ = line_;
    if (at_ < text_.size() && text_[at_] == '\r') ++at_;
    if (at_ < text_.size() && text_[at_] == '\n' &&
        (at_ == start + line.size() || text_[at_ - 1] == '\r'))
      ++at_;
    ++line_;
    return true;
  }
  [[nodiscard]] std::size_t tokenLine() const noexcept { return token_line_; }
  [[nodiscard]] std::size_t line() const noexcept { return line_; }
  [[nodiscard]] std::size_t takenLine() const noexcept { return current_line_; }
  [[nodiscard]] std::size_t remaining() const noexcept { return text_.size() - at_; }

 private:
  std::string_view text_;
  std::size_t at_ = 0;
  std::size_t line_ = 1;
  std::size_t token_line_ = 1;
  std::size_t current_line_ = 1;
};

inline bool bvhChannelFromName(std::string_view s, BvhChannel& c) noexcept {
  for (int n = 0; n < 6; ++n)
    if (equalsIgnoringCase(s, bvhChannelName(static_cast<BvhChannel>(n)))) {
      c = static_cast<BvhChannel>(n);
      return true;
    }
  return false;
}

}  // namespace detail

/// Parses the text of a BVH file.
///
/// Accepts: one ROOT; JOINT and End Site nesting to any depth (the parser keeps its own
/// stack, so deep hostile input cannot overflow the call stack); OFFSET and CHANNELS in
/// either order; any number of channels per joint, position channels anywhere among them,
/// any rotation order (repeated axes too); keywords in any case; tabs, blank lines, LF,
/// CRLF, CR or mixed line endings; a joint name that is the rest of its line (names are
/// kept as written, even with ':' or blanks; see sanitizeBvhNames before encoding);
/// "Frames: N" / "Frame Time: t" with or without a blank after the colon.
/// The motion section must hold exactly `Frames` lines (blank lines aside) of exactly
/// channelCount() numbers each: a mismatch in either direction is an error, because a
/// frame count the data does not back is a truncated or corrupt file.
///
/// \param text  the whole file
/// \param name  used in error messages: "name:line: ..."
/// Errors: kiip::fail("name:line: ..."). Allocation is bounded by the size of `text` (a
/// huge `Frames:` without the data to back it is rejected before anything is reserved).
///
/// **Example**
/// \code
/// kiip::io::BvhFile walk = kiip::io::readBvh("walk.bvh");
/// auto world_T_joint = kiip::io::bvhWorldTransforms(walk, 0);
/// \endcode
inline BvhFile parseBvh(std::string_view text, std::string_view name = "<memory>") {
  using namespace detail;
  BvhLexer lex(text);
  std::string_view token;
  BvhFile file;

  // Messages are built only on failure, piecewise (GCC 12's -Wrestrict misfires on
  // "'" + std::string(...) + "'" once this parser is inlined).
  auto expectToken = [&](std::string_view what, char quote = '\0') {
    if (lex.next(token)) return;
    std::string message = "unexpected end of file: expected ";
    if (quote) message += quote;
    message += what;
    if (quote) message += quote;
    failAt(name, lex.line(), message);
  };
  auto number = [&](std::string_view what) {
    expectToken(what);
    double v = 0.0;
    if (!parseDouble(token, v) || !std::isfinite(v))
      failAt(name, lex.tokenLine(),
             "expected " + std::string(what) + " (a finite number), found " + detail::quoted(token));
    return v;
  };
  auto keyword = [&](std::string_view kw) {
    expectToken(kw, '\'');
    if (equalsIgnoringCase(token, kw)) return;
    std::string message = "expected '";
    message += kw;
    message += "', found ";
    message += detail::quoted(token);
    failAt(name, lex.tokenLine(), message);
  };
  // Reads a joint name (the rest of the line); a '{' at its end opens the body.
  auto jointName = [&](std::string_view kind) {
    const std::size_t at = lex.line();
    std::string_view rest = lex.restOfLine();
    bool brace = false;
    if (!rest.empty() && rest.back() == '{') {
      rest = trim(rest.substr(0, rest.size() - 1));
      brace = true;
    }
    if (rest.empty()) failAt(name, at, std::string(kind) + " without a name");
    return std::pair{std::string(rest), brace};
  };

  keyword("HIERARCHY");
  keyword("ROOT");
  std::vector<int> stack;  // open joints; End Sites are handled inline
  std::vector<std::size_t> opened_on;
  std::vector<unsigned char> has_offset;
  auto open = [&](std::string_view kind, int parent) {
    const std::size_t at = lex.tokenLine();
    auto [joint_name, brace] = jointName(kind);
    if (!brace) keyword("{");
    BvhJoint joint;
    joint.name = std::move(joint_name);
    joint.parent = parent;
    file.joints.push_back(std::move(joint));
    stack.push_back(static_cast<int>(file.joints.size() - 1));
    opened_on.push_back(at);
    has_offset.push_back(0);
  };
  open("ROOT", -1);
  while (!stack.empty()) {
    if (!lex.next(token)) {
      const BvhJoint& j = file.joints[static_cast<std::size_t>(stack.back())];
      failAt(name, lex.line(),
             "unexpected end of file inside joint '" + j.name + "' (opened on line " +
                 std::to_string(opened_on.back()) + ")");
    }
    BvhJoint& joint = file.joints[static_cast<std::size_t>(stack.back())];
    const std::size_t at = lex.tokenLine();
    if (equalsIgnoringCase(token, "OFFSET")) {
      if (has_offset.back() != 0) failAt(name, at, "a second OFFSET in joint '" + joint.name + "'");
      for (int a = 0; a < 3; ++a) joint.offset[a] = number("an OFFSET coordinate");
      has_offset.back() = 1;
    } else if (equalsIgnoringCase(token, "CHANNELS")) {
      if (!joint.channels.empty())
        failAt(name, at, "a second CHANNELS line in joint '" + joint.name + "'");
      expectToken("the channel count");
      std::uint64_t count = 0;
      if (!parseCount(token, count))
        failAt(name, lex.tokenLine(), "expected the channel count, found " + detail::quoted(token));
      for (std::uint64_t c = 0; c < count; ++c) {
        if (!lex.next(token))
          failAt(name, lex.line(), "unexpected end of file: CHANNELS " + std::to_string(count) +
                                       " lists only " + std::to_string(c) + " channels");
        BvhChannel channel{};
        if (!bvhChannelFromName(token, channel))
          failAt(name, lex.tokenLine(),
                 "CHANNELS " + std::to_string(count) + " lists only " + std::to_string(c) +
                     " channel names, then " + detail::quoted(token) +
                     " (expected Xposition ... Zrotation)");
        joint.channels.push_back(channel);
      }
    } else if (equalsIgnoringCase(token, "JOINT")) {
      if (has_offset.back() == 0)
        failAt(name, at, "joint '" + joint.name + "' has no OFFSET before its children");
      open("JOINT", stack.back());
    } else if (equalsIgnoringCase(token, "End")) {
      std::string_view rest = lex.restOfLine();
      bool brace = false;
      if (!rest.empty() && rest.back() == '{') {
        rest = trim(rest.substr(0, rest.size() - 1));
        brace = true;
      }
      if (rest.size() < 4 || !equalsIgnoringCase(rest.substr(0, 4), "Site"))
        failAt(name, at, "expected 'End Site', found 'End " + std::string(rest) + "'");
      if (joint.endSite) failAt(name, at, "a second End Site in joint '" + joint.name + "'");
      if (!brace) keyword("{");
      keyword("OFFSET");
      for (int a = 0; a < 3; ++a) joint.endOffset[a] = number("an End Site OFFSET coordinate");
      keyword("}");
      joint.endSite = true;
    } else if (token == "}") {
      if (has_offset.back() == 0) failAt(name, at, "joint '" + joint.name + "' has no OFFSET");
      stack.pop_back();
      opened_on.pop_back();
      has_offset.pop_back();
    } else if (equalsIgnoringCase(token, "ROOT") || equalsIgnoringCase(token, "MOTION")) {
      failAt(name, at,
             detail::quoted(token) + " inside joint '" + joint.name + "': a '}' is missing");
    } else {
      failAt(name, at,
             "expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint '" + joint.name +
                 "', found " + detail::quoted(token));
    }
  }

  expectToken("'MOTION'");
  if (equalsIgnoringCase(token, "ROOT"))
    failAt(name, lex.tokenLine(), "a second ROOT: files with several hierarchies are not "
                                  "supported");
  if (!equalsIgnoringCase(token, "MOTION"))
    failAt(name, lex.tokenLine(), "expected 'MOTION' after the hierarchy, found " + detail::quoted(token));

  // "Frames: N", also "Frames:N" and "Frames : N".
  expectToken("'Frames:'");
  const std::size_t frames_line = lex.tokenLine();
  std::string_view value;
  if (token.size() > 7 && equalsIgnoringCase(token.substr(0, 7), "Frames:")) {
    value = token.substr(7);
  } else {
    if (!equalsIgnoringCase(token, "Frames:") && !equalsIgnoringCase(token, "Frames"))
      failAt(name, frames_line, "expected 'Frames:', found " + detail::quoted(token));
    expectToken("the frame count");
    if (token == ":") expectToken("the frame count");
    value = token;
  }
  std::uint64_t frames = 0;
  if (!parseCount(value, frames))
    failAt(name, lex.tokenLine(), "expected the frame count, found " + detail::quoted(value));

  // "Frame Time: t", also "Frame Time:t".
  keyword("Frame");
  expectToken("'Time:'");
  if (token.size() > 5 && equalsIgnoringCase(token.substr(0, 5), "Time:")) {
    value = token.substr(5);
  } else {
    if (!equalsIgnoringCase(token, "Time:") && !equalsIgnoringCase(token, "Time"))
      failAt(name, lex.tokenLine(), "expected 'Frame Time:', found 'Frame " +
                                        std::string(token) + "'");
    expectToken("the frame time");
    if (token == ":") expectToken("the frame time");
    value = token;
  }
  if (!parseDouble(value, file.frameTime) || !std::isfinite(file.frameTime) ||
      file.frameTime < 0.0)
    failAt(name, lex.tokenLine(),
           "expected the frame time in seconds (>= 0), found " + detail::quoted(value));
  std::string_view line;
  if (lex.takeLine(line) && !trim(line).empty())
    failAt(name, lex.takenLine(), "unexpected " + detail::quoted(trim(line)) + " after the frame time");

  const std::size_t channels = file.channelCount();
  // With no channels, frames would be blank lines that nothing bounds; such a file is
  // degenerate, and a huge count would later make the writer emit gigabytes.
  if (channels == 0 && frames > 0)
    failAt(name, frames_line,
           "'Frames: " + std::to_string(frames) + "' but the hierarchy has no channels");
  // Every value takes at least two bytes ("0 "), so the rest of the text bounds the frames.
  if (channels > 0 && frames > lex.remaining() / (2 * channels) + 1)
    failAt(name, frames_line,
           "Frames: " + std::to_string(frames) + " needs " + std::to_string(frames) + " x " +
               std::to_string(channels) + " values but the motion section has only " +
               std::to_string(lex.remaining()) + " bytes");
  file.frames = static_cast<std::size_t>(frames);
  file.values.reserve(file.frames * channels);
  std::size_t read = 0;
  while (lex.takeLine(line)) {
    line = trim(line);
    if (line.empty()) continue;
    const std::size_t at = lex.takenLine();
    if (read == file.frames)
      failAt(name, at,
             "more motion lines than 'Frames: " + std::to_string(file.frames) + "'");
    std::size_t found = 0;
    std::size_t pos = 0;
    while (pos < line.size()) {
      while (pos < line.size() && isBlank(line[pos])) ++pos;
      if (pos >= line.size()) break;
      std::size_t stop = pos;
      while (stop < line.size() && !isBlank(line[stop])) ++stop;
      const std::string_view cell = line.substr(pos, stop - pos);
      pos = stop;
      if (found == channels) {
        ++found;
        continue;
      }
      double v = 0.0;
      if (!parseDouble(cell, v) || !std::isfinite(v))
        failAt(name, at, "value " + std::to_string(found + 1) + ": expected a finite number, found " +
                             detail::quoted(cell));
      file.values.push_back(v);
      ++found;
    }
    if (found != channels) {
      while (pos < line.size()) {  // count the rest for the message
        while (pos < line.size() && isBlank(line[pos])) ++pos;
        if (pos >= line.size()) break;
        while (pos < line.size() && !isBlank(line[pos])) ++pos;
        ++found;
      }
      failAt(name, at,
             "expected " + std::to_string(channels) + " channel values, found " +
                 (found > channels ? "more" : std::to_string(found)));
    }
    ++read;
  }
  if (read != file.frames)
    failAt(name, frames_line,
           "'Frames: " + std::to_string(file.frames) + "' but the file has " +
               std::to_string(read) + " motion lines");
  return file;
}

/// Reads a BVH file; see parseBvh. Errors name the path.
inline BvhFile readBvh(const std::string& path) {
  const std::string text = detail::readTextFile(path);
  return parseBvh(text, path);
}

// ---------------------------------------------------------------------------------------
// Writing

namespace detail {

/// The rotation of a joint's rotation channels, multiplied in channel order.
inline Mat3d bvhChannelRotation(const BvhJoint& joint, const double* values) noexcept {
  Mat3d r = Mat3d::Identity();
  for (std::size_t c = 0; c < joint.channels.size(); ++c)
    if (isBvhRotation(joint.channels[c]))
      r = r * bvhAxisRotation(bvhAxis(joint.channels[c]), values[c]);
  return r;
}

/// The joint's rotation channels as an order, when they are exactly one per axis.
inline bool bvhPlainOrder(const BvhJoint& joint, BvhRotationOrder& order,
                          std::array<std::size_t, 3>& index) noexcept {
  std::array<int, 3> axes{};
  std::size_t n = 0;
  for (std::size_t c = 0; c < joint.channels.size(); ++c)
    if (isBvhRotation(joint.channels[c])) {
      if (n == 3) return false;
      axes[n] = bvhAxis(joint.channels[c]);
      index[n++] = c;
    }
  if (n != 3) return false;
  for (int o = 0; o < 6; ++o)
    if (bvhOrderAxes(static_cast<BvhRotationOrder>(o)) == axes) {
      order = static_cast<BvhRotationOrder>(o);
      return true;
    }
  return false;
}

}  // namespace detail

/// BVH text for `file`, in the form importers actually read:
/// - one item per line, a tab per nesting level (at most 32), LF line endings, numbers in shortest round-trip
///   form;
/// - joints depth first (children in index order), so motion columns follow the hierarchy;
/// - ROOT OFFSET 0 0 0, the root's offset folded into its three position channels;
/// - position channels first (all three, on the root and on any joint that had one), then
///   exactly three rotation channels on every joint: a joint's own order when it had one
///   rotation per axis (values copied unchanged), otherwise ZXY holding the same rotation
///   (a joint without rotation channels gets zeros);
/// - an End Site on every leaf: its own, or one along the leaf's offset (of the average bone
///   length, straight up, when the offset is zero);
/// - "Frames: N" equal to the number of motion lines and "Frame Time: t".
/// parseBvh(encodeBvh(f)) therefore has the same forward kinematics as f (up to rounding in
/// the folded root position and re-expressed rotations), and encodeBvh is idempotent on
/// its own output.
/// Errors (kiip::fail): a broken invariant (no joints, a second root, a parent after its
/// child, values not frames * channels), a non-finite value, offset or frame time, and a
/// name that is not isValidBvhName or is not unique (sanitizeBvhNames fixes both).
inline std::string encodeBvh(const BvhFile& file) {
  using detail::appendNumber;
  const std::size_t joint_count = file.joints.size();
  if (joint_count == 0) fail("encodeBvh: the file has no joints");
  const std::size_t channels = file.channelCount();
  if (file.values.size() != file.frames * channels)
    fail(("encodeBvh: " + std::to_string(file.values.size()) + " values for " +
          std::to_string(file.frames) + " frames of " + std::to_string(channels) + " channels")
             .c_str());
  if (!std::isfinite(file.frameTime) || file.frameTime < 0.0)
    fail("encodeBvh: the frame time must be finite and >= 0");
  for (std::size_t j = 0; j < joint_count; ++j) {
    const BvhJoint& joint = file.joints[j];
    if (!isValidBvhName(joint.name))
      fail(("encodeBvh: joint name " + detail::quoted(joint.name) +
            " must be letters, digits, '_' or '-' (see sanitizeBvhNames)")
               .c_str());
    if (j == 0 ? joint.parent != -1 : (joint.parent < 0 || static_cast<std::size_t>(joint.parent) >= j))
      fail(("encodeBvh: joint '" + joint.name +
            (j == 0 ? "' is first and must be the root (parent -1)"
                    : "' must have a parent listed before it"))
               .c_str());
    if (!joint.offset.allFinite() || !joint.endOffset.allFinite())
      fail(("encodeBvh: joint '" + joint.name + "' has a non-finite offset").c_str());
  }
  {
    std::vector<std::string_view> names;
    names.reserve(joint_count);
    for (const BvhJoint& joint : file.joints) names.emplace_back(joint.name);
    std::sort(names.begin(), names.end());
    const auto twin = std::adjacent_find(names.begin(), names.end());
    if (twin != names.end())
      fail(("encodeBvh: two joints are named '" + std::string(*twin) + "'").c_str());
  }
  for (std::size_t v = 0; v < file.values.size(); ++v)
    if (!std::isfinite(file.values[v]))
      fail(("encodeBvh: frame " + std::to_string(v / channels) + ", channel " +
            std::to_string(v % channels) + " is not finite")
               .c_str());

  // Depth-first order, children in index order.
  std::vector<std::vector<std::size_t>> children(joint_count);
  for (std::size_t j = 1; j < joint_count; ++j)
    children[static_cast<std::size_t>(file.joints[j].parent)].push_back(j);
  double bone_length = 0.0;
  std::size_t bones = 0;
  for (const BvhJoint& joint : file.joints)
    if (joint.parent >= 0 && joint.offset.norm() > 0.0) {
      bone_length += joint.offset.norm();
      ++bones;
    }
  bone_length = bones > 0 ? bone_length / static_cast<double>(bones) : 1.0;

  // Per joint: what gets written.
  struct Plan {
    bool positions = false;
    bool plain = false;  // rotation channels copied as they are
    BvhRotationOrder order = BvhRotationOrder::ZXY;
    std::array<std::size_t, 3> rotation_index{};
  };
  std::vector<Plan> plans(joint_count);
  for (std::size_t j = 0; j < joint_count; ++j) {
    const BvhJoint& joint = file.joints[j];
    Plan& plan = plans[j];
    plan.positions = j == 0;
    for (BvhChannel c : joint.channels) plan.positions = plan.positions || !isBvhRotation(c);
    plan.plain = detail::bvhPlainOrder(joint, plan.order, plan.rotation_index);
    if (!plan.plain) plan.order = BvhRotationOrder::ZXY;
  }

  std::string out;
  out.reserve(64 * joint_count + file.frames * (channels + 3 * joint_count) * 12 + 64);
  out += "HIERARCHY\n";
  struct Item {
    std::size_t joint;
    std::size_t next_child;
  };
  std::vector<Item> stack{{0, 0}};
  std::vector<std::size_t> order;  // joints in the order written
  // Indentation is capped so that a pathologically deep chain cannot make the output
  // quadratic in the joint count; it is cosmetic to every reader.
  auto indent = [&](std::size_t depth) { out.append(std::min<std::size_t>(depth, 32), '\t'); };
  auto vec = [&](const Vec3d& v) {
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      appendNumber(out, v[a] == 0.0 ? 0.0 : v[a]);  // no "-0" in the hierarchy
    }
  };
  auto header = [&](std::size_t j, std::size_t depth) {
    const BvhJoint& joint = file.joints[j];
    const Plan& plan = plans[j];
    indent(depth);
    out += j == 0 ? "ROOT " : "JOINT ";
    out += joint.name;
    out += '\n';
    indent(depth);
    out += "{\n";
    indent(depth + 1);
    out += "OFFSET";
    vec(j == 0 ? Vec3d::Zero() : joint.offset);
    out += '\n';
    indent(depth + 1);
    out += plan.positions ? "CHANNELS 6 Xposition Yposition Zposition" : "CHANNELS 3";
    for (int axis : bvhOrderAxes(plan.order)) {
      out += ' ';
      out += bvhChannelName(static_cast<BvhChannel>(3 + axis));
    }
    out += '\n';
    order.push_back(j);
  };
  header(0, 0);
  while (!stack.empty()) {
    Item& top = stack.back();
    const std::size_t depth = stack.size();
    if (top.next_child < children[top.joint].size()) {
      const std::size_t child = children[top.joint][top.next_child++];
      header(child, depth);
      stack.push_back({child, 0});
      continue;
    }
    const BvhJoint& joint = file.joints[top.joint];
    if (joint.endSite || children[top.joint].empty()) {
      Vec3d end = joint.endOffset;
      if (!joint.endSite) {
        end = joint.offset.norm() > 0.0 ? joint.offset : Vec3d(0.0, bone_length, 0.0);
      }
      indent(depth);
      out += "End Site\n";
      indent(depth);
      out += "{\n";
      indent(depth + 1);
      out += "OFFSET";
      vec(end);
      out += '\n';
      indent(depth);
      out += "}\n";
    }
    indent(depth - 1);
    out += "}\n";
    stack.pop_back();
  }

  out += "MOTION\nFrames: ";
  appendNumber(out, file.frames);
  out += "\nFrame Time: ";
  appendNumber(out, file.frameTime);
  out += '\n';
  const std::vector<std::size_t> first = file.channelOffsets();
  std::vector<Vec3d> previous(joint_count, Vec3d::Zero());
  for (std::size_t f = 0; f < file.frames; ++f) {
    const double* values = file.values.data() + f * channels;
    bool first_value = true;
    auto put = [&](double v) {
      if (!first_value) out += ' ';
      first_value = false;
      appendNumber(out, v);
    };
    for (std::size_t j : order) {
      const BvhJoint& joint = file.joints[j];
      const Plan& plan = plans[j];
      const double* own = values + first[j];
      if (plan.positions) {
        Vec3d p = j == 0 ? joint.offset : Vec3d::Zero();
        for (std::size_t c = 0; c < joint.channels.size(); ++c)
          if (!isBvhRotation(joint.channels[c])) p[bvhAxis(joint.channels[c])] += own[c];
        for (int a = 0; a < 3; ++a) put(p[a]);
      }
      if (plan.plain) {
        for (std::size_t index : plan.rotation_index) put(own[index]);
      } else {
        const Mat3d r = detail::bvhChannelRotation(joint, own);
        const Vec3d angles = bvhEulerAngles(r, plan.order, f > 0 ? &previous[j] : nullptr);
        previous[j] = angles;
        for (int a = 0; a < 3; ++a) put(angles[a]);
      }
    }
    out += '\n';
  }
  return out;
}

/// Writes `file` to `path`; see encodeBvh.
inline void writeBvh(const std::string& path, const BvhFile& file) {
  detail::writeTextFile(path, encodeBvh(file));
}

// ---------------------------------------------------------------------------------------
// Building an animation to write

/// Builds a BvhFile from a skeleton and per-frame local rotations (a solved or retargeted
/// animation): each joint gets three rotation channels in its chosen order, the root also
/// three position channels. Euler angles are chosen continuous from frame to frame.
/// Set-up / export code: allocates; errors through kiip::fail.
///
/// **Example**
/// \code
/// kiip::io::BvhBuilder b(1.0 / 120.0);
/// int hips = b.addJoint("Hips", -1, kiip::Vec3d::Zero());
/// int knee = b.addJoint("LeftKnee", hips, {10, -40, 0}, kiip::io::BvhRotationOrder::ZXY);
/// b.setEndSite(knee, {0, -40, 0});
/// b.addFrame({0, 90, 0}, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()});
/// kiip::io::writeBvh("take.bvh", b.file());
/// \endcode
class BvhBuilder {
 public:
  /// \param frame_time seconds per frame (> 0)
  explicit BvhBuilder(double frame_time) {
    if (!(frame_time > 0.0) || !std::isfinite(frame_time))
      fail("BvhBuilder: the frame time must be positive");
    file_.frameTime = frame_time;
  }

  /// Adds a joint and returns its index. The first joint is the root (parent -1); every
  /// later one names an earlier joint as its parent. `offset` is from the parent, in the
  /// parent's frame (for the root: its rest position, added to every frame's position).
  /// Names must satisfy isValidBvhName and be unique. Joints cannot be added after frames.
  int addJoint(std::string_view name, int parent, const Vec3d& offset,
               BvhRotationOrder order = BvhRotationOrder::ZXY) {
    if (file_.frames > 0) fail("BvhBuilder: add every joint before the first frame");
    if (!isValidBvhName(name))
      fail(("BvhBuilder: joint name " + detail::quoted(name) +
            " must be letters, digits, '_' or '-' (see sanitizeBvhName)")
               .c_str());
    if (file_.findJoint(name) >= 0)
      fail(("BvhBuilder: a joint is already named '" + std::string(name) + "'").c_str());
    const int index = static_cast<int>(file_.joints.size());
    if (index == 0 ? parent != -1 : (parent < 0 || parent >= index))
      fail(("BvhBuilder: joint '" + std::string(name) +
            (index == 0 ? "' is the first joint and must be the root (parent -1)"
                        : "' needs the index of an earlier joint as its parent"))
               .c_str());
    if (!offset.allFinite()) fail("BvhBuilder: a non-finite offset");
    BvhJoint joint;
    joint.name = std::string(name);
    joint.parent = parent;
    joint.offset = offset;
    if (index == 0)
      joint.channels = {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition};
    for (int axis : bvhOrderAxes(order)) joint.channels.push_back(static_cast<BvhChannel>(3 + axis));
    file_.joints.push_back(std::move(joint));
    orders_.push_back(order);
    previous_.emplace_back(Vec3d::Zero());
    return index;
  }

  /// Gives a joint an End Site at `offset` in its frame (leaves without one get a default
  /// when encoded; see encodeBvh).
  void setEndSite(int joint, const Vec3d& offset) {
    if (joint < 0 || static_cast<std::size_t>(joint) >= file_.joints.size())
      fail("BvhBuilder::setEndSite: no such joint");
    file_.joints[static_cast<std::size_t>(joint)].endSite = true;
    file_.joints[static_cast<std::size_t>(joint)].endOffset = offset;
  }

  /// Appends a frame: the root's position (parent frame of the root, file units, relative
  /// to its rest offset) and every joint's local rotation parent_R_joint, in joint index
  /// order (rotations.size() == joint count).
  void addFrame(const Vec3d& root_position, const std::vector<Eigen::Quaterniond>& rotations) {
    if (rotations.size() != file_.joints.size())
      fail(("BvhBuilder::addFrame: " + std::to_string(rotations.size()) + " rotations for " +
            std::to_string(file_.joints.size()) + " joints")
               .c_str());
    if (!root_position.allFinite()) fail("BvhBuilder::addFrame: a non-finite root position");
    for (int a = 0; a < 3; ++a) file_.values.push_back(root_position[a]);
    for (std::size_t j = 0; j < rotations.size(); ++j) {
      const Eigen::Quaterniond& q = rotations[j];
      if (!q.coeffs().allFinite() || q.norm() < 1e-12)
        fail("BvhBuilder::addFrame: a rotation is not a finite non-zero quaternion");
      const Vec3d angles = bvhEulerAngles(q.normalized().toRotationMatrix(), orders_[j],
                                          file_.frames > 0 ? &previous_[j] : nullptr);
      previous_[j] = angles;
      for (int a = 0; a < 3; ++a) file_.values.push_back(angles[a]);
    }
    ++file_.frames;
  }

  [[nodiscard]] const BvhFile& file() const noexcept { return file_; }
  [[nodiscard]] BvhFile take() noexcept { return std::move(file_); }

 private:
  BvhFile file_;
  std::vector<BvhRotationOrder> orders_;
  std::vector<Vec3d> previous_;
};

}  // namespace kiip::io
