// SPDX-License-Identifier: MIT
// The marker-set file: which capture labels sit on which limb of a topology, one line per
// limb ("upper_arm_l: LUPA LELB LSHO \"genou1_ NewMarker\""), and the mapping from a
// file's marker columns to the topology's marker slots that the solver's frames use. With
// `joint NAME: PARENT CHILD` lines the file defines its own skeleton (a RuntimeTopology).
// Each reader has a noexcept twin returning a Status (tryParseMarkerSet, tryMapMarkers ...).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/io/detail/parse_error.hpp"
#include "kiip/io/detail/text_file.hpp"
#include "kiip/io/detail/text_parse.hpp"
#include "kiip/topology/presets.hpp"
#include "kiip/topology/runtime.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::io {

/// The capture labels on each limb of `Topology`, in the topology's limb order.
/// Class invariant (after parseMarkerSet): labels[l].size() == topology.limbMarkers[l] for
/// every limb, and no label appears twice. With a RuntimeTopology, `topology` is the
/// skeleton the file defined (or FullBody, for a file without joint lines).
template <KiipTopology Topology>
struct MarkerSet {
  using Traits = TopologyTraitsOf<Topology>;
  static constexpr std::size_t limbCapacity = Traits::limbCapacity;

  /// The limbs and joints the labels belong to (empty for a compile-time topology).
  [[no_unique_address]] Traits topology{};
  /// labels[l][m]: the label of marker m of limb l (topology slot markerOffset[l] + m).
  std::array<std::vector<std::string>, limbCapacity> labels;
  /// Where the set came from, for error messages ("markers.txt" or "<memory>").
  std::string source = "<memory>";

  /// The class invariant, for a set built in code rather than parsed: InvalidInput naming
  /// the first limb with the wrong number of labels, an empty label or a label given twice;
  /// else Ok. noexcept and allocation-free.
  [[nodiscard]] Status check() const noexcept {
    for (std::size_t l = 0; l < topology.limbCount; ++l) {
      const std::string_view limb = topology.limbName(l);
      const auto expected = static_cast<std::size_t>(topology.limbMarkers[l]);
      if (labels[l].size() != expected)
        return Status::formatted(StatusCode::InvalidInput,
                                 "marker set: limb '%.*s' has %zu labels, the topology %zu",
                                 static_cast<int>(limb.size()), limb.data(), labels[l].size(),
                                 expected);
      for (std::size_t m = 0; m < labels[l].size(); ++m) {
        const std::string& label = labels[l][m];
        if (label.empty())
          return Status::formatted(StatusCode::InvalidInput,
                                   "marker set: label %zu of limb '%.*s' is empty", m + 1,
                                   static_cast<int>(limb.size()), limb.data());
        for (std::size_t k = 0; k <= l; ++k)
          for (std::size_t n = 0; n < (k == l ? m : labels[k].size()); ++n)
            if (labels[k][n] == label)
              return Status::formatted(StatusCode::InvalidInput,
                                       "marker set: the label '%.*s' is given twice",
                                       static_cast<int>(std::min<std::size_t>(label.size(), 60)),
                                       label.data());
      }
    }
    return Status::ok();
  }
};

namespace detail {

/// The topology's limb names, comma-separated, for "unknown limb" messages.
template <class Traits>
std::string knownLimbs(const Traits& topology) {
  std::string out;
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    if (l > 0) out += ", ";
    out += topology.limbName(l);
  }
  return out;
}

/// A label can be written bare when it has no blanks, quotes or '#'.
inline bool isBareLabel(std::string_view label) noexcept {
  if (label.empty()) return false;
  for (char c : label)
    if (isBlank(c) || c == '"' || c == '#') return false;
  return true;
}

/// A line's content without its comment ('#' outside quotes), trimmed.
inline std::string_view markerSetContent(std::string_view line) noexcept {
  bool in_quote = false;
  std::size_t end = 0;
  for (; end < line.size(); ++end) {
    if (line[end] == '"') in_quote = !in_quote;
    if (line[end] == '#' && !in_quote) break;
  }
  return trim(line.substr(0, end));
}

/// The name of a joint line ("joint hip_l: pelvis thigh_l"): what follows the word
/// `joint` before the ':'; empty when `head` (the text before the ':') is a limb's name.
inline std::string_view jointLineName(std::string_view head) noexcept {
  if (head.size() < 6 || head.substr(0, 5) != "joint" || !isBlank(head[5])) return {};
  return trim(head.substr(5));
}

/// A joint line as written.
struct JointLine {
  std::string name, parent, child;
  bool hinge = false;
  std::size_t line = 0;
};

}  // namespace detail

/// True when the marker-set text has `joint` lines, so that it defines its own skeleton
/// (read it with a RuntimeTopology).
inline bool definesSkeleton(std::string_view text) {
  detail::LineCursor lines(text);
  std::string_view line;
  while (lines.next(line)) {
    const std::string_view content = detail::markerSetContent(line);
    const std::size_t colon = content.find(':');
    if (colon != std::string_view::npos &&
        !detail::jointLineName(detail::trim(content.substr(0, colon))).empty())
      return true;
  }
  return false;
}

namespace detail {
/// parseMarkerSet's parse, into `set` (a default one); false at the first error.
template <KiipTopology Topology>
bool parseMarkerSet(ParseError& error, MarkerSet<Topology>& set, std::string_view text,
                    std::string_view name) {
  using Traits = TopologyTraitsOf<Topology>;
  constexpr std::size_t capacity = Traits::limbCapacity;
  set.source = std::string(name);
  // Own skeleton: limbs come from the limb lines, so there is no topology to check them
  // against until the end.
  const bool own_skeleton = Traits::isRuntime && definesSkeleton(text);
  if constexpr (Traits::isRuntime)
    if (!own_skeleton) set.topology = Traits::template of<FullBody>();
  const Traits& topology = set.topology;
  std::array<std::size_t, capacity> limb_line{};
  std::vector<std::string> limb_names;  // own skeleton: in file order
  std::vector<JointLine> joints;
  struct Seen {
    std::string_view label;
    std::size_t line;
    std::size_t limb;
  };
  std::vector<Seen> seen;
  auto limb_name_of = [&](std::size_t l) -> std::string {
    return own_skeleton ? limb_names[l] : std::string(topology.limbName(l));
  };
  LineCursor lines(text);
  std::string_view line;
  while (lines.next(line)) {
    const std::size_t at = lines.number();
    const std::string_view content = markerSetContent(line);
    if (content.empty()) continue;
    const std::size_t colon = content.find(':');
    if (colon == std::string_view::npos)
      return error.at(name, at,
                      "expected 'limb: label label ...', found " + detail::quoted(content));
    const std::string_view head = trim(content.substr(0, colon));
    if (const std::string_view joint = jointLineName(head); !joint.empty()) {
      if (!own_skeleton)
        return error.at(
            name, at,
            "a joint line defines the file's own skeleton, but this marker set is read for "
            "a compile-time topology; read it with a RuntimeTopology");
      std::vector<std::string_view> words;
      std::string_view rest = content.substr(colon + 1);
      for (;;) {
        while (!rest.empty() && isBlank(rest.front())) rest.remove_prefix(1);
        if (rest.empty()) break;
        std::size_t stop = 0;
        while (stop < rest.size() && !isBlank(rest[stop])) ++stop;
        words.push_back(rest.substr(0, stop));
        rest.remove_prefix(stop);
      }
      if (words.size() < 2 || words.size() > 3 || (words.size() == 3 && words[2] != "hinge"))
        return error.at(name, at,
                        "expected 'joint NAME: PARENT_LIMB CHILD_LIMB' (optionally followed by "
                        "'hinge'), found " +
                            detail::quoted(content));
      for (const JointLine& other : joints)
        if (other.name == joint)
          return error.at(name, at,
                          "joint '" + std::string(joint) + "' is already defined on line " +
                              std::to_string(other.line));
      joints.push_back({std::string(joint), std::string(words[0]), std::string(words[1]),
                        words.size() == 3, at});
      continue;
    }
    const std::string_view limb_name = head;
    std::size_t l = 0;
    if (own_skeleton) {
      l = limb_names.size();
      for (std::size_t k = 0; k < limb_names.size(); ++k)
        if (limb_names[k] == limb_name) l = k;
      if (l == limb_names.size()) {
        if (l >= capacity)
          return error.at(name, at,
                          "limb '" + std::string(limb_name) + "' is limb " + std::to_string(l + 1) +
                              ", but this RuntimeTopology holds at most " +
                              std::to_string(capacity) + " limbs (MaxLimbs)");
        limb_names.emplace_back(limb_name);
      }
    } else {
      const auto limb = topology.findLimb(limb_name);
      if (!limb)
        return error.at(
            name, at,
            "unknown limb " + detail::quoted(limb_name) + "; known limbs: " + knownLimbs(topology));
      l = static_cast<std::size_t>(*limb);
    }
    if (limb_line[l] != 0)
      return error.at(name, at,
                      "limb '" + std::string(limb_name) + "' is already listed on line " +
                          std::to_string(limb_line[l]));
    limb_line[l] = at;
    std::string_view rest = content.substr(colon + 1);
    auto& labels = set.labels[l];
    for (;;) {
      while (!rest.empty() && isBlank(rest.front())) rest.remove_prefix(1);
      if (rest.empty()) break;
      std::string_view label;
      if (rest.front() == '"') {
        const std::size_t close = rest.find('"', 1);
        if (close == std::string_view::npos)
          return error.at(name, at, "a quoted label is not closed: " + detail::quoted(rest));
        label = trim(rest.substr(1, close - 1));
        rest.remove_prefix(close + 1);
        if (!rest.empty() && !isBlank(rest.front()))
          return error.at(name, at,
                          "expected a blank after the quoted label \"" + std::string(label) +
                              "\", found " + detail::quoted(rest));
        if (label.empty()) return error.at(name, at, "an empty label (\"\")");
      } else {
        std::size_t stop = 0;
        while (stop < rest.size() && !isBlank(rest[stop])) ++stop;
        label = rest.substr(0, stop);
        rest.remove_prefix(stop);
        if (label.find('"') != std::string_view::npos)
          return error.at(name, at,
                          "a '\"' inside the label " + detail::quoted(label) +
                              "; quote the whole label instead");
      }
      for (const Seen& s : seen)
        if (s.label == label) {
          std::string message = "label '" + std::string(label) + "' is already used ";
          message += s.line == at ? std::string("on this line")
                                  : "on line " + std::to_string(s.line) + " (" +
                                        limb_name_of(s.limb) + ")";
          return error.at(name, at, message);
        }
      seen.push_back({label, at, l});
      labels.emplace_back(label);
    }
    if (own_skeleton) {
      if (labels.size() < 3)
        return error.at(name, at,
                        "limb '" + std::string(limb_name) + "' has " +
                            std::to_string(labels.size()) +
                            " label(s); a rigid fit needs at least 3");
      if (labels.size() > static_cast<std::size_t>(Traits::limbMarkerCapacity))
        return error.at(name, at,
                        "limb '" + std::string(limb_name) + "' has " +
                            std::to_string(labels.size()) +
                            " labels, but this RuntimeTopology holds at most " +
                            std::to_string(Traits::limbMarkerCapacity) +
                            " markers on one limb (MaxLimbMarkers)");
      continue;
    }
    const std::size_t expected = static_cast<std::size_t>(topology.limbMarkers[l]);
    if (labels.size() < 3)
      return error.at(name, at,
                      "limb '" + std::string(limb_name) + "' has " + std::to_string(labels.size()) +
                          " label(s); a rigid fit needs at least 3, and the topology puts " +
                          std::to_string(expected) + " markers on it");
    if (labels.size() != expected)
      return error.at(name, at,
                      "limb '" + std::string(limb_name) + "' has " + std::to_string(labels.size()) +
                          " labels but the topology puts " + std::to_string(expected) +
                          " markers on it");
  }
  if constexpr (Traits::isRuntime) {
    if (own_skeleton) {
      std::vector<LimbSpec> limb_specs;
      for (std::size_t l = 0; l < limb_names.size(); ++l)
        limb_specs.push_back({limb_names[l], static_cast<int>(set.labels[l].size())});
      std::vector<JointSpec> joint_specs;
      for (const JointLine& j : joints)
        joint_specs.push_back({j.name, j.parent, j.child, j.hinge});
      const TopologyCheck check = Traits::check(limb_specs, joint_specs, set.topology);
      if (!check.status) {
        const std::size_t at =
            check.joint >= 0 && static_cast<std::size_t>(check.joint) < joints.size()
                ? joints[static_cast<std::size_t>(check.joint)].line
            : check.limb >= 0 && static_cast<std::size_t>(check.limb) < limb_names.size()
                ? limb_line[static_cast<std::size_t>(check.limb)]
                : 0;
        return error.at(name, at, check.status.reason());
      }
      return true;
    }
  }
  std::string missing;
  for (std::size_t l = 0; l < topology.limbCount; ++l)
    if (limb_line[l] == 0) {
      if (!missing.empty()) missing += ", ";
      missing += topology.limbName(l);
    }
  if (!missing.empty())
    return error.at(name, 0, "every limb of the topology must be listed; missing: " + missing);
  return true;
}

template <KiipTopology Topology>
bool readMarkerSet(ParseError& error, MarkerSet<Topology>& set, const std::string& path) {
  std::string text;
  return readTextFile(error, text, path) && parseMarkerSet(error, set, text, path);
}
}  // namespace detail

/// Parses a marker-set file for `Topology`.
///
/// Format: one line per limb, `limb: label label ...`. `#` starts a comment (outside
/// quotes); blank lines are ignored; labels are separated by blanks, and a label containing
/// blanks or '#' is written in double quotes ("genou1_ NewMarker"; a label cannot contain
/// '"'). The limb name is everything before the first ':' (trimmed), so labels themselves
/// may contain ':' ("Subject:LASI"). Labels are listed in the limb's marker order.
///
/// Lines `joint NAME: PARENT_LIMB CHILD_LIMB`, optionally followed by `hinge`, make the
/// file define its own skeleton: its limbs are the limb lines (in file order, as many
/// markers as labels) and its joints the joint lines; read it with a RuntimeTopology,
/// which is then checked as validateTopology checks a compile-time one (snake_case unique
/// names, at least 3 markers per limb, every joint between two known limbs, one root, no
/// cycle) and against its capacities. Without joint lines the file is for `Topology`
/// itself, or FullBody when `Topology` is a RuntimeTopology.
///
/// \param text  the whole file
/// \param name  used in error messages: "name:line: ..."
/// Errors (kiip::fail, or tryParseMarkerSet's Status; each naming the line): a line without ':'; an
/// unknown limb (the message lists the known limbs); a limb listed twice (both lines); a label used
/// twice (both lines); an unterminated quote or empty label; a limb whose label count differs from
/// the topology's marker count for it (fewer than 3 is always wrong: a rigid fit needs 3); and,
/// naming the file, a topology limb that the file does not list. With joint lines: a malformed
/// joint line, a joint defined twice, a joint line read for a compile-time topology, and every
/// topology check above, on the line of the limb or joint at fault.
///
/// **Example**
/// \code
/// auto set = kiip::io::readMarkerSet<kiip::FullBody>("markers.txt");
/// auto walk = kiip::io::readTrc("walk.trc");
/// std::vector<int> column = kiip::io::mapMarkers(set, walk.labels);
/// // marker slot k of a FullBody frame is walk.point(frame, column[k])
/// \endcode
template <KiipTopology Topology>
MarkerSet<Topology> parseMarkerSet(std::string_view text, std::string_view name = "<memory>") {
  return detail::valueOrFail(MarkerSet<Topology>(),
                             [&](detail::ParseError& error, MarkerSet<Topology>& set) {
                               return detail::parseMarkerSet(error, set, text, name);
                             });
}

/// parseMarkerSet without exceptions: Ok with the set in `out`, or InvalidInput with
/// parseMarkerSet's message (cut to Status::kCapacity - 1 characters) and `out` unchanged.
/// The same with -fno-exceptions (docs/errors.md).
template <KiipTopology Topology>
[[nodiscard]] Status tryParseMarkerSet(MarkerSet<Topology>& out, std::string_view text,
                                       std::string_view name = "<memory>") noexcept {
  return detail::statusOf(out, [&](detail::ParseError& error, MarkerSet<Topology>& set) {
    return detail::parseMarkerSet(error, set, text, name);
  });
}

/// Reads a marker-set file; see parseMarkerSet. Errors name the path.
template <KiipTopology Topology>
MarkerSet<Topology> readMarkerSet(const std::string& path) {
  return detail::valueOrFail(MarkerSet<Topology>(),
                             [&](detail::ParseError& error, MarkerSet<Topology>& set) {
                               return detail::readMarkerSet(error, set, path);
                             });
}

/// readMarkerSet without exceptions, as tryParseMarkerSet (ReaderFailed when the file
/// cannot be read).
template <KiipTopology Topology>
[[nodiscard]] Status tryReadMarkerSet(MarkerSet<Topology>& out, const std::string& path) noexcept {
  return detail::statusOf(out, [&](detail::ParseError& error, MarkerSet<Topology>& set) {
    return detail::readMarkerSet(error, set, path);
  });
}

/// The marker-set file for `set`: a comment line, then one `limb: label ...` line per limb
/// in topology order, quoting labels that hold blanks or '#'. parseMarkerSet reads it back
/// to an equal set. Errors (kiip::fail): an empty label or one containing '"' or a line
/// break, which the format cannot hold.
template <KiipTopology Topology>
std::string encodeMarkerSet(const MarkerSet<Topology>& set) {
  const auto& topology = set.topology;
  std::string out = "# Kiip marker set: limb: label label ... (one line per limb)\n";
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    out += topology.limbName(l);
    out += ':';
    for (const std::string& label : set.labels[l]) {
      if (label.empty() || detail::trim(label) != label ||
          label.find_first_of("\"\r\n") != std::string::npos)
        fail("encodeMarkerSet: the label " + detail::quoted(label) +
             " cannot be written (empty, blanks at an end, a '\"' or a line break)");
      out += ' ';
      if (detail::isBareLabel(label)) {
        out += label;
      } else {
        out += '"';
        out += label;
        out += '"';
      }
    }
    out += '\n';
  }
  if constexpr (TopologyTraitsOf<Topology>::isRuntime) {
    for (std::size_t j = 0; j < topology.jointCount; ++j) {
      out += "joint ";
      out += topology.jointName(j);
      out += ": ";
      out += topology.limbName(static_cast<std::size_t>(topology.jointParent[j]));
      out += ' ';
      out += topology.limbName(static_cast<std::size_t>(topology.jointChild[j]));
      if (topology.jointHinge[j]) out += " hinge";
      out += '\n';
    }
  }
  return out;
}

/// Writes `set` to `path`; see encodeMarkerSet.
template <KiipTopology Topology>
void writeMarkerSet(const std::string& path, const MarkerSet<Topology>& set) {
  detail::writeTextFile(path, encodeMarkerSet(set));
}

namespace detail {
template <KiipTopology Topology>
bool mapMarkers(ParseError& error, std::vector<int>& column, const MarkerSet<Topology>& set,
                const std::vector<std::string>& file_labels, bool ignore_prefix) {
  const auto& topology = set.topology;
  column.assign(topology.markerCount, -1);
  std::string missing, ambiguous;
  std::size_t missing_count = 0;
  for (std::size_t l = 0; l < topology.limbCount; ++l) {
    if (set.labels[l].size() != static_cast<std::size_t>(topology.limbMarkers[l]))
      return error.at(set.source, 0,
                      "limb '" + std::string(topology.limbName(l)) + "' has " +
                          std::to_string(set.labels[l].size()) + " labels but the topology puts " +
                          std::to_string(topology.limbMarkers[l]) + " markers on it");
    for (std::size_t m = 0; m < set.labels[l].size(); ++m) {
      const std::string_view want = detail::trim(set.labels[l][m]);
      int exact = -1, by_suffix = -1, exact_count = 0, suffix_count = 0;
      for (std::size_t c = 0; c < file_labels.size(); ++c) {
        const std::string_view have = detail::trim(file_labels[c]);
        if (have == want) {
          exact = static_cast<int>(c);
          ++exact_count;
        } else if (ignore_prefix) {
          const std::size_t colon = have.rfind(':');
          if (colon != std::string_view::npos && detail::trim(have.substr(colon + 1)) == want) {
            by_suffix = static_cast<int>(c);
            ++suffix_count;
          }
        }
      }
      const int found = exact >= 0 ? exact : by_suffix;
      const int count = exact >= 0 ? exact_count : suffix_count;
      if (found < 0) {
        if (!missing.empty()) missing += ", ";
        // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "'" + std::string.
        missing += '\'';
        missing += want;
        missing += "' (";
        missing += topology.limbName(l);
        missing += ')';
        ++missing_count;
      } else if (count > 1) {
        if (!ambiguous.empty()) ambiguous += ", ";
        ambiguous += '\'';
        ambiguous += want;
        ambiguous += "' (";
        ambiguous += std::to_string(count);
        ambiguous += " columns)";
      }
      column[static_cast<std::size_t>(topology.markerOffset[l]) + m] = found;
    }
  }
  if (!missing.empty())
    return error.at(set.source, 0,
                    std::to_string(missing_count) +
                        " label(s) of the marker set are not in the "
                        "file: " +
                        missing);
  if (!ambiguous.empty())
    return error.at(set.source, 0, "label(s) match more than one file column: " + ambiguous);
  return true;
}
}  // namespace detail

/// For each topology marker slot (markerOffset order: limb by limb, in the set's label
/// order), the index of the matching entry of `file_labels` (e.g. MarkerTrajectories::
/// labels).
///
/// Matching trims both sides and is exact (case-sensitive). When no file label matches
/// exactly and `ignore_prefix` is set, a file label also matches after dropping everything
/// up to its last ':' ("Subject:LASI" matches LASI), as Vicon writes them.
/// Errors (kiip::fail, or tryMapMarkers' Status): labels of the set that the file lacks (all
/// listed, with their limbs), and labels that match more than one file column (ambiguous).
/// Set-up code: allocates.
template <KiipTopology Topology>
std::vector<int> mapMarkers(const MarkerSet<Topology>& set,
                            const std::vector<std::string>& file_labels,
                            bool ignore_prefix = true) {
  return detail::valueOrFail(
      std::vector<int>(), [&](detail::ParseError& error, std::vector<int>& column) {
        return detail::mapMarkers(error, column, set, file_labels, ignore_prefix);
      });
}

/// mapMarkers without exceptions: Ok with the columns in `out`, or InvalidInput with
/// mapMarkers' message (cut to Status::kCapacity - 1 characters) and `out` unchanged.
/// The same with -fno-exceptions (docs/errors.md).
template <KiipTopology Topology>
[[nodiscard]] Status tryMapMarkers(std::vector<int>& out, const MarkerSet<Topology>& set,
                                   const std::vector<std::string>& file_labels,
                                   bool ignore_prefix = true) noexcept {
  return detail::statusOf(out, [&](detail::ParseError& error, std::vector<int>& column) {
    return detail::mapMarkers(error, column, set, file_labels, ignore_prefix);
  });
}

}  // namespace kiip::io
