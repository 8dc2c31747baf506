// SPDX-License-Identifier: MIT
// The calibration file: a versioned text format holding every field of kiip::Calibration,
// numbers as hexadecimal floats, so that a session saved after its gym motion is re-run
// later (save -> load -> solve) with bit-identical joints. Set-up code; errors name the line,
// through kiip::fail or, from the noexcept try* forms, as a Status.
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "kiip/calibration/calibration.hpp"
#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/io/detail/parse_error.hpp"
#include "kiip/io/detail/text_file.hpp"
#include "kiip/io/detail/text_parse.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::io {

/// The format version written by encodeCalibration and the only one decodeCalibration reads.
inline constexpr int calibrationFileVersion = 1;

namespace detail {

/// `value` as a C99 hexadecimal float ("0x1.8p+1", "-0x0p+0"): exact for every double,
/// independent of the locale.
inline void appendHexFloat(std::string& out, double value) {
  if (!std::isfinite(value)) fail("encodeCalibration: a calibration value is not finite");
  char buffer[40];
  const bool negative = std::signbit(value);
  const auto [end, ec] =
      std::to_chars(buffer, buffer + sizeof buffer, negative ? -value : value,
                    std::chars_format::hex);
  if (ec != std::errc()) fail("encodeCalibration: a value could not be formatted");
  out += negative ? "-0x" : "0x";
  out.append(buffer, static_cast<std::size_t>(end - buffer));
}

/// Parses a whole token as a finite number: a hexadecimal float ("0x1.8p+1", sign allowed)
/// or, for hand-edited files, a decimal one ("0.25"). Locale-independent.
inline bool parseCalibrationNumber(std::string_view token, double& value) noexcept {
  bool negative = false;
  std::string_view s = token;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    s.remove_prefix(2);
    if (s.empty() || s.front() == '-' || s.front() == '+') return false;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value,
                                           std::chars_format::hex);
    if (ec != std::errc() || end != s.data() + s.size()) return false;
  } else {
    if (s.empty() || s.front() == '-' || s.front() == '+') return false;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value,
                                           std::chars_format::general);
    if (ec != std::errc() || end != s.data() + s.size()) return false;
  }
  if (negative) value = -value;
  return std::isfinite(value);
}

template <class S>
constexpr std::string_view scalarName() noexcept {
  return std::is_same_v<S, float> ? "float" : "double";
}

}  // namespace detail

/// \brief The calibration as the text of a calibration file.
///
/// Format (version 1), one item per line, `#` starts a comment, blank lines are ignored:
/// \code
/// kiip-calibration 1
/// topology FullBody
/// scalar double                        # the S it was saved from (informative)
/// limbs 17 lower_torso upper_torso ... # counts and names, in topology order
/// joints 16 waist neck ...
/// skeleton <joint> <parent limb> <child limb> [hinge]   # RuntimeTopology only: its tree
/// markers 62
/// marker <limb> <n> x y z              # markerTemplate of the limb's n-th marker (1-based)
/// joint <name> parent x y z child x y z bone b   # jointInParent, jointInChild, boneLength
///                                      # (+ " uncalibrated": jointCalibrated false)
/// limb <name> length l residual r frame xx xy xz yx yy yz zx zy zz
///                                      # limbLength, typicalResidual, anatomicalFrame
///                                      # (its x, y and z columns, each as 3 numbers)
/// end
/// \endcode
/// Numbers are C99 hexadecimal floats (as printf's %a), exact for every float and double;
/// positions in metres, in the template (base-pose world) frame.
/// \param topology_name  written on the `topology` line; decodeCalibration checks it.
/// \param comment        written as `#` lines after the first line (e.g. the calibration
///                       report); may hold several lines.
/// Errors (kiip::fail): a non-finite value. Set-up code: allocates.
///
/// **Example**
/// \code
/// kiip::io::saveCalibration("session.kcal", calibration, "FullBody",
///                           kiip::formatReport(report));
/// auto again = kiip::io::loadCalibration<double, kiip::FullBody>("session.kcal", "FullBody");
/// assert(again == calibration);
/// \endcode
template <class S, class Topology>
std::string encodeCalibration(const Calibration<S, Topology>& calibration,
                              std::string_view topology_name, std::string_view comment = {}) {
  static_assert(std::is_same_v<S, float> || std::is_same_v<S, double>,
                "kiip: calibration files hold float or double calibrations");
  const Calibration<S, Topology>& c = calibration;
  const auto& T = c.topology;
  if (topology_name.empty() || topology_name.find_first_of(" \t\r\n#") != std::string_view::npos)
    fail("encodeCalibration: the topology name must be one word");
  std::string out = "kiip-calibration " + std::to_string(calibrationFileVersion) + "\n";
  detail::LineCursor comment_lines(comment);
  std::string_view line;
  while (comment_lines.next(line)) {
    out += line.empty() ? "#" : "# ";
    out += line;
    out += '\n';
  }
  out += "topology ";
  out += topology_name;
  out += "\nscalar ";
  out += detail::scalarName<S>();
  out += "\nlimbs " + std::to_string(T.limbCount);
  for (std::size_t l = 0; l < T.limbCount; ++l) {
    out += ' ';
    out += T.limbName(l);
  }
  out += "\njoints " + std::to_string(T.jointCount);
  for (std::size_t j = 0; j < T.jointCount; ++j) {
    out += ' ';
    out += T.jointName(j);
  }
  if constexpr (TopologyTraitsOf<Topology>::isRuntime) {
    for (std::size_t j = 0; j < T.jointCount; ++j) {
      out += "\nskeleton ";
      out += T.jointName(j);
      out += ' ';
      out += T.limbName(static_cast<std::size_t>(T.jointParent[j]));
      out += ' ';
      out += T.limbName(static_cast<std::size_t>(T.jointChild[j]));
      if (T.jointHinge[j]) out += " hinge";
    }
  }
  out += "\nmarkers " + std::to_string(T.markerCount) + '\n';
  auto vec = [&](const Vec3<S>& v) {
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      detail::appendHexFloat(out, static_cast<double>(v[a]));
    }
  };
  auto num = [&](S v) {
    out += ' ';
    detail::appendHexFloat(out, static_cast<double>(v));
  };
  out += "# marker <limb> <n> x y z: template positions, metres, base-pose world frame\n";
  for (std::size_t l = 0; l < T.limbCount; ++l)
    for (int i = 0; i < T.limbMarkers[l]; ++i) {
      out += "marker ";
      out += T.limbName(l);
      out += ' ' + std::to_string(i + 1);
      vec(c.markerTemplate[static_cast<std::size_t>(T.markerOffset[l] + i)]);
      out += '\n';
    }
  out += "# joint <name> parent x y z child x y z bone b\n";
  for (std::size_t j = 0; j < T.jointCount; ++j) {
    out += "joint ";
    out += T.jointName(j);
    out += " parent";
    vec(c.jointInParent[j]);
    out += " child";
    vec(c.jointInChild[j]);
    out += " bone";
    num(c.boneLength[j]);
    if (!c.jointCalibrated[j]) out += " uncalibrated";
    out += '\n';
  }
  out += "# limb <name> length l residual r frame <x axis> <y axis> <z axis>\n";
  for (std::size_t l = 0; l < T.limbCount; ++l) {
    out += "limb ";
    out += T.limbName(l);
    out += " length";
    num(c.limbLength[l]);
    out += " residual";
    num(c.typicalResidual[l]);
    out += " frame";
    for (int col = 0; col < 3; ++col) vec(c.anatomicalFrame[l].col(col));
    out += '\n';
  }
  out += "end\n";
  return out;
}

namespace detail {
/// decodeCalibration's parse, into `c` (a Calibration of `topology`); false at the first
/// error, recorded in `error`.
template <class S, class Topology>
bool decodeCalibration(ParseError& error, Calibration<S, Topology>& c, std::string_view text,
                       const TopologyTraitsOf<Topology>& topology, std::string_view topology_name,
                       std::string_view name) {
  static_assert(std::is_same_v<S, float> || std::is_same_v<S, double>,
                "kiip: calibration files hold float or double calibrations");
  const auto& T = topology;
  std::vector<char> have_marker(T.markerCount, 0);
  std::vector<char> have_joint(T.jointCount, 0);
  std::vector<char> have_limb(T.limbCount, 0);
  std::vector<char> have_skeleton(T.jointCount, 0);
  std::size_t skeleton_lines = 0;
  bool have_topology = false, have_scalar = false, have_limbs = false, have_joints = false,
       have_markers = false, ended = false, first = true;

  detail::LineCursor lines(text);
  std::string_view line;
  std::vector<std::string_view> tokens;
  std::size_t at = 0;
  const std::string shown = topology_name.empty()
                                ? std::string("the topology")
                                : "topology '" + std::string(topology_name) + "'";
  auto number = [&](std::string_view token, S& value) {
    double v = 0.0;
    if (!parseCalibrationNumber(token, v))
      return error.at(name, at, "expected a finite number, found ", detail::quoted(token));
    value = static_cast<S>(v);
    return true;
  };
  auto expect = [&](std::size_t index, std::string_view word) {
    if (tokens[index] != word)
      return error.at(name, at, "expected '", word, "', found ", detail::quoted(tokens[index]));
    return true;
  };
  auto vec = [&](std::size_t index, Vec3<S>& v) {
    return number(tokens[index], v.x()) && number(tokens[index + 1], v.y()) &&
           number(tokens[index + 2], v.z());
  };
  auto count = [&](std::string_view what, std::size_t expected) {
    if (tokens.size() < 2) return error.at(name, at, "'" + std::string(what) + "' needs a count");
    std::uint64_t n = 0;
    if (!detail::parseCount(tokens[1], n))
      return error.at(name, at, "expected a count, found " + detail::quoted(tokens[1]));
    if (n != expected)
      return error.at(name, at,
                      "the file has " + std::to_string(n) + " " + std::string(what) + " but " +
                          shown + " has " + std::to_string(expected));
    return true;
  };
  auto names = [&](std::string_view what, std::string_view one, std::size_t expected,
                   auto name_of) {
    if (!count(what, expected)) return false;
    if (tokens.size() != 2 + expected)
      return error.at(name, at,
                      "'" + std::string(what) + " " + std::to_string(expected) +
                          "' must be followed by " + std::to_string(expected) + " names, found " +
                          std::to_string(tokens.size() - 2));
    for (std::size_t i = 0; i < expected; ++i)
      if (tokens[2 + i] != name_of(i))
        return error.at(name, at,
                        std::string(one) + " " + std::to_string(i + 1) + " is " +
                            detail::quoted(tokens[2 + i]) + " in the file but '" +
                            std::string(name_of(i)) + "' in " + shown);
    return true;
  };
  auto once = [&](bool& seen, std::string_view key) {
    if (seen) return error.at(name, at, "'", key, "' is given twice");
    seen = true;
    return true;
  };
  auto sized = [&](std::size_t n, std::string_view form) {
    if (tokens.size() != n)
      return error.at(name, at,
                      "expected '" + std::string(form) + "' (" + std::to_string(n) +
                          " items), found " + std::to_string(tokens.size()) + " items");
    return true;
  };

  while (lines.next(line)) {
    at = lines.number();
    const std::size_t hash = line.find('#');
    const std::string_view content = detail::trim(line.substr(0, hash));
    if (content.empty()) continue;
    detail::splitBlanks(content, tokens);
    if (ended) return error.at(name, at, "text after 'end': " + detail::quoted(content));
    if (first) {
      first = false;
      if (tokens[0] != "kiip-calibration")
        return error.at(name, at,
                        "not a Kiip calibration file: expected 'kiip-calibration " +
                            std::to_string(calibrationFileVersion) + "', found " +
                            detail::quoted(content));
      std::uint64_t version = 0;
      if (tokens.size() != 2 || !detail::parseCount(tokens[1], version))
        return error.at(name, at,
                        "expected 'kiip-calibration <version>', found " + detail::quoted(content));
      if (version != static_cast<std::uint64_t>(calibrationFileVersion))
        return error.at(name, at,
                        "calibration file version " + std::to_string(version) +
                            " is not supported; this Kiip reads version " +
                            std::to_string(calibrationFileVersion));
      continue;
    }
    const std::string_view key = tokens[0];
    const bool header_done = have_topology && have_scalar && have_limbs && have_joints &&
                             have_markers;
    if (key == "topology") {
      if (!once(have_topology, key) || !sized(2, "topology <name>")) return false;
      if (!topology_name.empty() && tokens[1] != topology_name)
        return error.at(name, at,
                        "the calibration is for topology " + detail::quoted(tokens[1]) + ", not '" +
                            std::string(topology_name) + "'");
    } else if (key == "scalar") {
      if (!once(have_scalar, key) || !sized(2, "scalar float|double")) return false;
      if (tokens[1] != "float" && tokens[1] != "double")
        return error.at(name, at,
                        "expected 'float' or 'double', found " + detail::quoted(tokens[1]));
    } else if (key == "limbs") {
      if (!once(have_limbs, key) ||
          !names("limbs", "limb", T.limbCount, [&](std::size_t l) { return T.limbName(l); }))
        return false;
    } else if (key == "joints") {
      if (!once(have_joints, key) ||
          !names("joints", "joint", T.jointCount, [&](std::size_t j) { return T.jointName(j); }))
        return false;
    } else if (key == "skeleton") {
      if (tokens.size() != 4 && !(tokens.size() == 5 && tokens[4] == "hinge"))
        return error.at(name, at,
                        "expected 'skeleton <joint> <parent limb> <child limb> [hinge]', found " +
                            detail::quoted(content));
      const auto joint = T.findJoint(tokens[1]);
      if (!joint)
        return error.at(name, at, "unknown joint " + detail::quoted(tokens[1]) + " in " + shown);
      const auto j = static_cast<std::size_t>(*joint);
      if (have_skeleton[j])
        return error.at(name, at, "'skeleton " + std::string(tokens[1]) + "' is given twice");
      have_skeleton[j] = 1;
      ++skeleton_lines;
      const std::string_view parent = T.limbName(static_cast<std::size_t>(T.jointParent[j]));
      const std::string_view child = T.limbName(static_cast<std::size_t>(T.jointChild[j]));
      const bool hinge = tokens.size() == 5;
      if (tokens[2] != parent || tokens[3] != child || hinge != static_cast<bool>(T.jointHinge[j]))
        return error.at(name, at,
                        "joint '" + std::string(tokens[1]) + "' joins " + std::string(tokens[2]) +
                            " to " + std::string(tokens[3]) + (hinge ? " (hinge)" : "") +
                            " in the file but " + std::string(parent) + " to " +
                            std::string(child) + (T.jointHinge[j] ? " (hinge)" : "") + " in " +
                            shown);
    } else if (key == "markers") {
      if (!once(have_markers, key) || !count("markers", T.markerCount) ||
          !sized(2, "markers <count>"))
        return false;
    } else if (key == "marker" || key == "joint" || key == "limb") {
      if (!header_done)
        return error.at(
            name, at,
            "'" + std::string(key) +
                "' before the header (topology, scalar, limbs, joints, markers) is complete");
      if (key == "marker") {
        if (!sized(6, "marker <limb> <n> x y z")) return false;
        const auto limb = T.findLimb(tokens[1]);
        if (!limb) return error.at(name, at, "unknown limb " + detail::quoted(tokens[1]));
        const auto l = static_cast<std::size_t>(*limb);
        std::uint64_t n = 0;
        if (!detail::parseCount(tokens[2], n) || n < 1 ||
            n > static_cast<std::uint64_t>(T.limbMarkers[l]))
          return error.at(name, at,
                          "marker number " + detail::quoted(tokens[2]) + " of limb '" +
                              std::string(tokens[1]) + "' must be 1 to " +
                              std::to_string(T.limbMarkers[l]));
        const auto m = static_cast<std::size_t>(T.markerOffset[l]) + static_cast<std::size_t>(n - 1);
        if (have_marker[m])
          return error.at(name, at,
                          "marker " + std::string(tokens[1]) + " " + std::string(tokens[2]) +
                              " is given twice");
        have_marker[m] = 1;
        if (!vec(3, c.markerTemplate[m])) return false;
      } else if (key == "joint") {
        // An optional 13th token marks a joint no trial moved (calibrateTrials).
        const bool uncalibrated = tokens.size() == 13 && tokens[12] == "uncalibrated";
        if (uncalibrated) tokens.pop_back();
        if (!sized(12, "joint <name> parent x y z child x y z bone b [uncalibrated]")) return false;
        const auto joint = T.findJoint(tokens[1]);
        if (!joint) return error.at(name, at, "unknown joint " + detail::quoted(tokens[1]));
        const auto j = static_cast<std::size_t>(*joint);
        if (have_joint[j])
          return error.at(name, at, "joint '" + std::string(tokens[1]) + "' is given twice");
        have_joint[j] = 1;
        if (!expect(2, "parent") || !expect(6, "child") || !expect(10, "bone") ||
            !vec(3, c.jointInParent[j]) || !vec(7, c.jointInChild[j]) ||
            !number(tokens[11], c.boneLength[j]))
          return false;
        c.jointCalibrated[j] = !uncalibrated;
      } else {
        if (!sized(16, "limb <name> length l residual r frame <9 numbers>")) return false;
        const auto limb = T.findLimb(tokens[1]);
        if (!limb) return error.at(name, at, "unknown limb " + detail::quoted(tokens[1]));
        const auto l = static_cast<std::size_t>(*limb);
        if (have_limb[l])
          return error.at(name, at, "limb '" + std::string(tokens[1]) + "' is given twice");
        have_limb[l] = 1;
        if (!expect(2, "length") || !expect(4, "residual") || !expect(6, "frame") ||
            !number(tokens[3], c.limbLength[l]) || !number(tokens[5], c.typicalResidual[l]))
          return false;
        for (int col = 0; col < 3; ++col) {
          Vec3<S> axis;
          if (!vec(7 + 3 * static_cast<std::size_t>(col), axis)) return false;
          c.anatomicalFrame[l].col(col) = axis;
        }
      }
    } else if (key == "end") {
      if (!sized(1, "end")) return false;
      ended = true;
    } else {
      return error.at(name, at, "unknown item " + detail::quoted(key));
    }
  }
  if (first) return error.at(name, 0, "empty file: not a Kiip calibration file");
  if (!ended)
    return error.at(name, lines.number(),
                    "the file ends without 'end': it is truncated (last line " +
                        std::to_string(lines.number()) + ")");
  std::string missing;
  auto note = [&](std::string what) {
    if (missing.size() > 200) return;
    if (!missing.empty()) missing += ", ";
    missing += what;
  };
  if (!have_topology) note("topology");
  if (!have_scalar) note("scalar");
  if (!have_limbs) note("limbs");
  if (!have_joints) note("joints");
  if (!have_markers) note("markers");
  for (std::size_t l = 0; l < T.limbCount; ++l)
    for (int i = 0; i < T.limbMarkers[l]; ++i)
      if (!have_marker[static_cast<std::size_t>(T.markerOffset[l] + i)])
        note("marker " + std::string(T.limbName(l)) + " " + std::to_string(i + 1));
  for (std::size_t j = 0; j < T.jointCount; ++j)
    if (!have_joint[j]) note("joint " + std::string(T.jointName(j)));
  for (std::size_t l = 0; l < T.limbCount; ++l)
    if (!have_limb[l]) note("limb " + std::string(T.limbName(l)));
  if (skeleton_lines > 0)
    for (std::size_t j = 0; j < T.jointCount; ++j)
      if (!have_skeleton[j]) note("skeleton " + std::string(T.jointName(j)));
  if (!missing.empty()) return error.at(name, 0, "missing: " + missing);
  return true;
}
}  // namespace detail

/// \brief Reads the text of a calibration file (see encodeCalibration for the format).
///
/// \param text           the whole file
/// \param topology_name  the name the file must carry on its `topology` line; empty: any
///                       name (the limbs, joints and counts are checked all the same)
/// \param name           used in error messages: "name:line: what is wrong"
/// Every field must appear exactly once, and the file must end with `end` (so a truncated
/// file is an error). The topology name, the limb and joint counts and names (in order) and
/// the marker count must match `Topology` (`topology`, for a RuntimeTopology), and so must
/// each `skeleton` line where the file has them (a RuntimeTopology's file does). Numbers may be
/// hexadecimal or decimal floats; non-finite ones are errors. A file saved from float loads into
/// double exactly; one saved from double loads into float rounded to nearest (as
/// Calibration::cast).
/// Errors (kiip::fail, or tryDecodeCalibration's Status; naming the line): a missing or unknown
/// first line or version, a topology mismatch, an unknown key, limb, joint or marker number, a
/// field given twice, a wrong number of values, a bad number, text after `end`, a missing field.
/// Set-up code: allocates.
template <class S, class Topology>
Calibration<S, Topology> decodeCalibration(std::string_view text,
                                           const TopologyTraitsOf<Topology>& topology,
                                           std::string_view topology_name = {},
                                           std::string_view name = "<memory>") {
  return detail::valueOrFail(Calibration<S, Topology>(topology), [&](detail::ParseError& error,
                                                                     Calibration<S, Topology>& c) {
    return detail::decodeCalibration(error, c, text, topology, topology_name, name);
  });
}

/// decodeCalibration without exceptions: Ok with the calibration in `out`, or InvalidInput
/// with decodeCalibration's message (cut to Status::kCapacity - 1 characters) and `out`
/// unchanged. The same with -fno-exceptions (docs/errors.md).
template <class S, class Topology>
[[nodiscard]] Status tryDecodeCalibration(Calibration<S, Topology>& out, std::string_view text,
                                          const TopologyTraitsOf<Topology>& topology,
                                          std::string_view topology_name = {},
                                          std::string_view name = "<memory>") noexcept {
  return detail::statusOf([&](detail::ParseError& error) {
    Calibration<S, Topology> c(topology);
    if (!detail::decodeCalibration(error, c, text, topology, topology_name, name)) return false;
    out = std::move(c);
    return true;
  });
}

/// The same for a compile-time topology.
template <class S, class Topology>
  requires TopologyDescription<Topology>
Calibration<S, Topology> decodeCalibration(std::string_view text,
                                           std::string_view topology_name = {},
                                           std::string_view name = "<memory>") {
  return decodeCalibration<S, Topology>(text, TopologyTraits<Topology>{}, topology_name, name);
}
/// tryDecodeCalibration for a compile-time topology.
template <class S, class Topology>
requires TopologyDescription<Topology>
[[nodiscard]] Status tryDecodeCalibration(Calibration<S, Topology>& out, std::string_view text,
                                          std::string_view topology_name = {},
                                          std::string_view name = "<memory>") noexcept {
  return tryDecodeCalibration(out, text, TopologyTraits<Topology>{}, topology_name, name);
}

/// Writes `calibration` to `path` (see encodeCalibration). Errors name the path.
template <class S, class Topology>
void saveCalibration(const std::string& path, const Calibration<S, Topology>& calibration,
                     std::string_view topology_name, std::string_view comment = {}) {
  detail::writeTextFile(path, encodeCalibration(calibration, topology_name, comment));
}

namespace detail {
template <class S, class Topology>
bool loadCalibration(ParseError& error, Calibration<S, Topology>& c, const std::string& path,
                     const TopologyTraitsOf<Topology>& topology, std::string_view topology_name) {
  std::string text;
  return readTextFile(error, text, path) &&
         decodeCalibration(error, c, text, topology, topology_name, path);
}
}  // namespace detail

/// Reads the calibration file at `path` (see decodeCalibration); errors name the path and
/// line ("session.kcal:12: ...").
template <class S, class Topology>
  requires TopologyDescription<Topology>
Calibration<S, Topology> loadCalibration(const std::string& path,
                                         std::string_view topology_name = {}) {
    return detail::valueOrFail(
        Calibration<S, Topology>(), [&](detail::ParseError& error, Calibration<S, Topology>& c) {
          return detail::loadCalibration(error, c, path, TopologyTraits<Topology>{}, topology_name);
        });
}
/// The same for a RuntimeTopology: the file must hold this topology (names, counts, tree).
template <class S, class Topology>
Calibration<S, Topology> loadCalibration(const std::string& path,
                                         const TopologyTraitsOf<Topology>& topology,
                                         std::string_view topology_name = {}) {
  return detail::valueOrFail(Calibration<S, Topology>(topology), [&](detail::ParseError& error,
                                                                     Calibration<S, Topology>& c) {
    return detail::loadCalibration(error, c, path, topology, topology_name);
  });
}

/// loadCalibration without exceptions, as tryDecodeCalibration (ReaderFailed when the file
/// cannot be read); `out` keeps its value on failure.
template <class S, class Topology>
[[nodiscard]] Status tryLoadCalibration(Calibration<S, Topology>& out, const std::string& path,
                                        const TopologyTraitsOf<Topology>& topology,
                                        std::string_view topology_name = {}) noexcept {
  return detail::statusOf([&](detail::ParseError& error) {
    Calibration<S, Topology> c(topology);
    if (!detail::loadCalibration(error, c, path, topology, topology_name)) return false;
    out = std::move(c);
    return true;
  });
}
/// The same for a compile-time topology.
template <class S, class Topology>
requires TopologyDescription<Topology>
[[nodiscard]] Status tryLoadCalibration(Calibration<S, Topology>& out, const std::string& path,
                                        std::string_view topology_name = {}) noexcept {
  return tryLoadCalibration(out, path, TopologyTraits<Topology>{}, topology_name);
}

}  // namespace kiip::io
