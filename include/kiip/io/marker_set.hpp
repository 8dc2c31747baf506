// SPDX-License-Identifier: MIT
// The marker-set file: which capture labels sit on which limb of a topology, one line per
// limb ("upper_arm_l: LUPA LELB LSHO \"genou1_ NewMarker\""), and the mapping from a
// file's marker columns to the topology's marker slots that the solver's frames use.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/io/detail/text_file.hpp"
#include "kiip/io/detail/text_parse.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::io {

/// The capture labels on each limb of `Topology`, in the topology's limb order.
/// Class invariant (after parseMarkerSet): labels[l].size() == Traits::limbMarkers[l] for
/// every limb, and no label appears twice.
template <TopologyDescription Topology>
struct MarkerSet {
  using Traits = TopologyTraits<Topology>;
  static constexpr std::size_t limbCount = Traits::limbCount;

  /// labels[l][m]: the label of marker m of limb l (topology slot markerOffset[l] + m).
  std::array<std::vector<std::string>, limbCount> labels;
  /// Where the set came from, for error messages ("markers.txt" or "<memory>").
  std::string source = "<memory>";

  /// The class invariant, for a set built in code rather than parsed: InvalidInput naming
  /// the first limb with the wrong number of labels, an empty label or a label given twice;
  /// else Ok. noexcept and allocation-free.
  [[nodiscard]] Status check() const noexcept {
    for (std::size_t l = 0; l < limbCount; ++l) {
      const std::string_view limb = Traits::limbName(l);
      const auto expected = static_cast<std::size_t>(Traits::limbMarkers[l]);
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
template <TopologyDescription Topology>
std::string knownLimbs() {
  std::string out;
  for (std::size_t l = 0; l < TopologyTraits<Topology>::limbCount; ++l) {
    if (l > 0) out += ", ";
    out += TopologyTraits<Topology>::limbName(l);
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

}  // namespace detail

/// Parses a marker-set file for `Topology`.
///
/// Format: one line per limb, `limb: label label ...`. `#` starts a comment (outside
/// quotes); blank lines are ignored; labels are separated by blanks, and a label containing
/// blanks or '#' is written in double quotes ("genou1_ NewMarker"; a label cannot contain
/// '"'). The limb name is everything before the first ':' (trimmed), so labels themselves
/// may contain ':' ("Subject:LASI"). Labels are listed in the limb's marker order.
///
/// \param text  the whole file
/// \param name  used in error messages: "name:line: ..."
/// Errors (kiip::fail, each naming the line): a line without ':'; an unknown limb (the
/// message lists the known limbs); a limb listed twice (both lines); a label used twice
/// (both lines); an unterminated quote or empty label; a limb whose label count differs
/// from the topology's marker count for it (fewer than 3 is always wrong: a rigid fit needs
/// 3); and, naming the file, a topology limb that the file does not list.
///
/// **Example**
/// \code
/// auto set = kiip::io::readMarkerSet<kiip::FullBody>("markers.txt");
/// auto walk = kiip::io::readTrc("walk.trc");
/// std::vector<int> column = kiip::io::mapMarkers(set, walk.labels);
/// // marker slot k of a FullBody frame is walk.point(frame, column[k])
/// \endcode
template <TopologyDescription Topology>
MarkerSet<Topology> parseMarkerSet(std::string_view text, std::string_view name = "<memory>") {
  using namespace detail;
  using Traits = TopologyTraits<Topology>;
  MarkerSet<Topology> set;
  set.source = std::string(name);
  std::array<std::size_t, Traits::limbCount> limb_line{};
  struct Seen {
    std::string_view label;
    std::size_t line;
    std::size_t limb;
  };
  std::vector<Seen> seen;
  LineCursor lines(text);
  std::string_view line;
  while (lines.next(line)) {
    const std::size_t at = lines.number();
    // Split off the comment, honouring quotes so that a quoted label may hold '#'.
    bool in_quote = false;
    std::size_t end = 0;
    for (; end < line.size(); ++end) {
      if (line[end] == '"') in_quote = !in_quote;
      if (line[end] == '#' && !in_quote) break;
    }
    const std::string_view content = trim(line.substr(0, end));
    if (content.empty()) continue;
    const std::size_t colon = content.find(':');
    if (colon == std::string_view::npos)
      failAt(name, at, "expected 'limb: label label ...', found " + detail::quoted(content));
    const std::string_view limb_name = trim(content.substr(0, colon));
    const auto limb = Traits::findLimb(limb_name);
    if (!limb)
      failAt(name, at,
             "unknown limb " + detail::quoted(limb_name) + "; known limbs: " + knownLimbs<Topology>());
    const std::size_t l = static_cast<std::size_t>(*limb);
    if (limb_line[l] != 0)
      failAt(name, at,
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
          failAt(name, at, "a quoted label is not closed: " + detail::quoted(rest));
        label = trim(rest.substr(1, close - 1));
        rest.remove_prefix(close + 1);
        if (!rest.empty() && !isBlank(rest.front()))
          failAt(name, at, "expected a blank after the quoted label \"" + std::string(label) +
                               "\", found " + detail::quoted(rest));
        if (label.empty()) failAt(name, at, "an empty label (\"\")");
      } else {
        std::size_t stop = 0;
        while (stop < rest.size() && !isBlank(rest[stop])) ++stop;
        label = rest.substr(0, stop);
        rest.remove_prefix(stop);
        if (label.find('"') != std::string_view::npos)
          failAt(name, at, "a '\"' inside the label " + detail::quoted(label) +
                               "; quote the whole label instead");
      }
      for (const Seen& s : seen)
        if (s.label == label) {
          std::string message = "label '" + std::string(label) + "' is already used ";
          message += s.line == at ? std::string("on this line")
                                  : "on line " + std::to_string(s.line) + " (" +
                                        std::string(Traits::limbName(s.limb)) + ")";
          failAt(name, at, message);
        }
      seen.push_back({label, at, l});
      labels.emplace_back(label);
    }
    const std::size_t expected = static_cast<std::size_t>(Traits::limbMarkers[l]);
    if (labels.size() < 3)
      failAt(name, at,
             "limb '" + std::string(limb_name) + "' has " + std::to_string(labels.size()) +
                 " label(s); a rigid fit needs at least 3, and the topology puts " +
                 std::to_string(expected) + " markers on it");
    if (labels.size() != expected)
      failAt(name, at,
             "limb '" + std::string(limb_name) + "' has " + std::to_string(labels.size()) +
                 " labels but the topology puts " + std::to_string(expected) +
                 " markers on it");
  }
  std::string missing;
  for (std::size_t l = 0; l < Traits::limbCount; ++l)
    if (limb_line[l] == 0) {
      if (!missing.empty()) missing += ", ";
      missing += Traits::limbName(l);
    }
  if (!missing.empty())
    failAt(name, 0, "every limb of the topology must be listed; missing: " + missing);
  return set;
}

/// Reads a marker-set file; see parseMarkerSet. Errors name the path.
template <TopologyDescription Topology>
MarkerSet<Topology> readMarkerSet(const std::string& path) {
  const std::string text = detail::readTextFile(path);
  return parseMarkerSet<Topology>(text, path);
}

/// The marker-set file for `set`: a comment line, then one `limb: label ...` line per limb
/// in topology order, quoting labels that hold blanks or '#'. parseMarkerSet reads it back
/// to an equal set. Errors (kiip::fail): an empty label or one containing '"' or a line
/// break, which the format cannot hold.
template <TopologyDescription Topology>
std::string encodeMarkerSet(const MarkerSet<Topology>& set) {
  using Traits = TopologyTraits<Topology>;
  std::string out = "# Kiip marker set: limb: label label ... (one line per limb)\n";
  for (std::size_t l = 0; l < Traits::limbCount; ++l) {
    out += Traits::limbName(l);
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
  return out;
}

/// Writes `set` to `path`; see encodeMarkerSet.
template <TopologyDescription Topology>
void writeMarkerSet(const std::string& path, const MarkerSet<Topology>& set) {
  detail::writeTextFile(path, encodeMarkerSet(set));
}

/// For each topology marker slot (markerOffset order: limb by limb, in the set's label
/// order), the index of the matching entry of `file_labels` (e.g. MarkerTrajectories::
/// labels).
///
/// Matching trims both sides and is exact (case-sensitive). When no file label matches
/// exactly and `ignore_prefix` is set, a file label also matches after dropping everything
/// up to its last ':' ("Subject:LASI" matches LASI), as Vicon writes them.
/// Errors (kiip::fail): labels of the set that the file lacks (all listed, with their
/// limbs), and labels that match more than one file column (ambiguous).
/// Set-up code: allocates.
template <TopologyDescription Topology>
std::vector<int> mapMarkers(const MarkerSet<Topology>& set,
                            const std::vector<std::string>& file_labels,
                            bool ignore_prefix = true) {
  using Traits = TopologyTraits<Topology>;
  std::vector<int> column(Traits::markerCount, -1);
  std::string missing, ambiguous;
  std::size_t missing_count = 0;
  for (std::size_t l = 0; l < Traits::limbCount; ++l) {
    if (set.labels[l].size() != static_cast<std::size_t>(Traits::limbMarkers[l]))
      detail::failAt(set.source, 0,
             "limb '" + std::string(Traits::limbName(l)) + "' has " +
                 std::to_string(set.labels[l].size()) + " labels but the topology puts " +
                 std::to_string(Traits::limbMarkers[l]) + " markers on it");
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
        missing += Traits::limbName(l);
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
      column[static_cast<std::size_t>(Traits::markerOffset[l]) + m] = found;
    }
  }
  if (!missing.empty())
    detail::failAt(set.source, 0,
                   std::to_string(missing_count) + " label(s) of the marker set are not in the "
                   "file: " + missing);
  if (!ambiguous.empty())
    detail::failAt(set.source, 0, "label(s) match more than one file column: " + ambiguous);
  return column;
}

}  // namespace kiip::io
