// SPDX-License-Identifier: MIT
// TRC (Motion Analysis / OpenSim marker trajectories) read and write: a tab-separated text
// file of labelled 3-D marker positions per frame, read into MarkerTrajectories and written
// back from it. Set-up code: allocates, reports bad input with kiip::fail("file:line: ..."),
// or as a Status from tryParseTrc / tryReadTrc (noexcept, also without exceptions).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/io/detail/parse_error.hpp"
#include "kiip/io/detail/text_file.hpp"
#include "kiip/io/detail/text_parse.hpp"
#include "kiip/io/trajectories.hpp"

namespace kiip::io {

/// What a TRC header says beyond what MarkerTrajectories keeps. The reader fills it when
/// asked; the data lines, not the header, decide the frame count and first frame.
struct TrcHeader {
  std::string fileName;              ///< 4th cell of the PathFileType line
  double dataRate = 0.0;             ///< DataRate
  double cameraRate = 0.0;           ///< CameraRate
  std::int64_t numFrames = -1;       ///< NumFrames as declared (-1 when absent)
  std::int64_t numMarkers = -1;      ///< NumMarkers as declared
  std::string units;                 ///< Units as written (before normalising)
  double origDataRate = 0.0;         ///< OrigDataRate
  std::int64_t origDataStartFrame = -1;  ///< OrigDataStartFrame
  std::int64_t origNumFrames = -1;   ///< OrigNumFrames
};

namespace detail {

/// "mm", "cm" or "m" for the unit spellings TRC writers use; empty for anything else.
inline std::string_view canonicalTrcUnit(std::string_view unit) noexcept {
  for (std::string_view mm : {"mm", "millimeter", "millimeters", "millimetre", "millimetres"})
    if (equalsIgnoringCase(unit, mm)) return "mm";
  for (std::string_view cm : {"cm", "centimeter", "centimeters", "centimetre", "centimetres"})
    if (equalsIgnoringCase(unit, cm)) return "cm";
  for (std::string_view m : {"m", "meter", "meters", "metre", "metres"})
    if (equalsIgnoringCase(unit, m)) return "m";
  return {};
}

/// The cells of a header line after trimming each one, with trailing empty cells dropped
/// (FiLMBOX and Kaydara end every line with a tab).
inline void trcCells(std::string_view line, std::vector<std::string_view>& cells) {
  splitTabs(line, cells);
  for (auto& cell : cells) cell = trim(cell);
  while (!cells.empty() && cells.back().empty()) cells.pop_back();
}

inline bool isMissingCell(std::string_view cell) noexcept {
  return cell.empty() || equalsIgnoringCase(cell, "nan") || equalsIgnoringCase(cell, "-nan") ||
         equalsIgnoringCase(cell, "1.#QNAN") || equalsIgnoringCase(cell, "-1.#IND");
}

}  // namespace detail

namespace detail {
/// parseTrc's parse, into `out`; false at the first error, recorded in `error`.
inline bool parseTrc(ParseError& error, MarkerTrajectories& out, std::string_view text,
                     std::string_view name, TrcHeader* header) {
  LineCursor lines(text);
  std::string_view line;
  std::vector<std::string_view> cells;
  TrcHeader head;

  auto needLine = [&](std::string_view what) {
    if (!lines.next(line))
      return error.at(name, lines.number() + 1, "unexpected end of file: expected ", what);
    return true;
  };

  if (!needLine("the PathFileType line")) return false;
  trcCells(line, cells);
  if (cells.empty() || !equalsIgnoringCase(cells[0], "PathFileType"))
    return error.at(name, lines.number(),
                    "not a TRC file: expected 'PathFileType' first, found " +
                        detail::quoted(cells.empty() ? std::string_view() : cells[0]));
  if (cells.size() > 3) head.fileName = std::string(cells[3]);

  if (!needLine("the header keys (DataRate CameraRate NumFrames NumMarkers Units ...)"))
    return false;
  std::vector<std::string_view> keys;
  trcCells(line, keys);
  if (!needLine("the header values")) return false;
  const std::size_t values_line = lines.number();
  trcCells(line, cells);
  std::string_view units_cell;
  bool have_markers = false, have_rate = false, have_units = false;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::string_view key = keys[k];
    const std::string_view value = k < cells.size() ? cells[k] : std::string_view();
    auto number = [&](double& v) {
      if (!parseDouble(value, v) || !std::isfinite(v))
        return error.at(name, values_line, key, ": expected a number, found ", detail::quoted(value));
      return true;
    };
    auto integer = [&](std::int64_t& v) {
      if (!parseInteger(value, v))
        return error.at(name, values_line, key, ": expected an integer, found ", detail::quoted(value));
      return true;
    };
    bool read = true;
    if (equalsIgnoringCase(key, "DataRate")) {
      read = number(head.dataRate);
      have_rate = true;
    } else if (equalsIgnoringCase(key, "CameraRate")) {
      if (!value.empty()) read = number(head.cameraRate);
    } else if (equalsIgnoringCase(key, "NumFrames")) {
      if (!value.empty()) read = integer(head.numFrames);
    } else if (equalsIgnoringCase(key, "NumMarkers")) {
      read = integer(head.numMarkers);
      have_markers = true;
    } else if (equalsIgnoringCase(key, "Units")) {
      units_cell = value;
      have_units = true;
    } else if (equalsIgnoringCase(key, "OrigDataRate")) {
      if (!value.empty()) read = number(head.origDataRate);
    } else if (equalsIgnoringCase(key, "OrigDataStartFrame")) {
      if (!value.empty()) read = integer(head.origDataStartFrame);
    } else if (equalsIgnoringCase(key, "OrigNumFrames")) {
      if (!value.empty()) read = integer(head.origNumFrames);
    }
    if (!read) return false;
  }
  if (!have_rate) return error.at(name, values_line - 1, "the header has no DataRate");
  if (!have_markers) return error.at(name, values_line - 1, "the header has no NumMarkers");
  if (!have_units) return error.at(name, values_line - 1, "the header has no Units");
  if (!(head.dataRate > 0.0))
    return error.at(
        name, values_line,
        "DataRate must be positive, found " + detail::quoted(cells.empty() ? "" : cells[0]));
  head.units = std::string(units_cell);
  const std::string_view unit = canonicalTrcUnit(units_cell);
  if (unit.empty())
    return error.at(name, values_line,
                    "unknown Units " + detail::quoted(units_cell) + "; expected mm, cm or m");
  // Each marker needs at least 3 bytes of text per frame ("\t\t\t"); a NumMarkers larger than
  // the whole file is hostile or corrupt and must not size anything.
  if (head.numMarkers < 0 || static_cast<std::uint64_t>(head.numMarkers) > text.size())
    return error.at(name, values_line,
                    "NumMarkers " + detail::quoted(std::to_string(head.numMarkers)) +
                        " is impossible for a file of this size");
  const std::size_t markers = static_cast<std::size_t>(head.numMarkers);

  if (!needLine("the marker-name line (Frame# Time name ...)")) return false;
  const std::size_t names_line = lines.number();
  splitTabs(line, cells);
  for (auto& cell : cells) cell = trim(cell);
  while (!cells.empty() && cells.back().empty()) cells.pop_back();
  if (cells.size() < 2 || !equalsIgnoringCase(cells[0], "Frame#"))
    return error.at(name, names_line,
                    "expected the marker-name line to start with 'Frame#' and 'Time', found " +
                        detail::quoted(cells.empty() ? std::string_view() : cells[0]));
  const std::vector<std::string_view> names(cells.begin() + 2, cells.end());
  out = MarkerTrajectories();
  out.rate = head.dataRate;
  out.units = std::string(unit);
  out.labels.reserve(markers);
  // Two layouts exist: each name followed by two empty cells (the name sits over its X
  // column), or one name per cell (biobuddy). Decide by the empty cells, check the count.
  bool spread = names.size() > 1;
  for (std::size_t i = 0; i < names.size(); ++i)
    if ((i % 3 == 0) == names[i].empty()) spread = false;
  if (spread) {
    for (std::size_t i = 0; i < names.size(); i += 3) out.labels.emplace_back(names[i]);
  } else {
    for (std::string_view n : names) {
      if (n.empty())
        return error.at(name, names_line,
                        "a marker name is empty (names must be one per cell, or "
                        "each followed by two empty cells)");
      out.labels.emplace_back(n);
    }
  }
  if (out.labels.size() != markers)
    return error.at(name, names_line,
                    "NumMarkers says " + std::to_string(markers) + " markers but this line names " +
                        std::to_string(out.labels.size()));

  if (!needLine("the coordinate-name line (X1 Y1 Z1 ...)")) return false;
  trcCells(line, cells);
  if (markers > 0) {
    std::size_t first = 0;
    while (first < cells.size() && cells[first].empty()) ++first;
    double probe = 0.0;
    if (first < cells.size() && parseDouble(cells[first], probe))
      return error.at(name, lines.number(),
                      "expected the coordinate-name line (X1 Y1 Z1 ...), found "
                      "numbers: is the marker-name line missing?");
  }

  // Each frame line holds at least "1\t0\n": a bound on how many frames the rest can hold.
  const std::size_t max_frames = lines.remaining() / 4 + 1;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  bool first_line = true;
  while (lines.next(line)) {
    if (trim(line).empty()) continue;
    const std::size_t at = lines.number();
    splitTabs(line, cells);
    while (!cells.empty() && trim(cells.back()).empty()) cells.pop_back();
    if (cells.size() < 2)
      return error.at(name, at,
                      "expected 'Frame# Time x y z ...', found " + detail::quoted(trim(line)));
    std::int64_t frame_number = 0;
    double frame_number_real = 0.0, time = 0.0;
    const std::string_view frame_cell = trim(cells[0]);
    if (!parseInteger(frame_cell, frame_number)) {
      // A few writers print the frame number as "1.000".
      if (!parseDouble(frame_cell, frame_number_real) || !std::isfinite(frame_number_real) ||
          frame_number_real != std::floor(frame_number_real) ||
          std::fabs(frame_number_real) > 9e15)
        return error.at(name, at,
                        "Frame#: expected an integer, found " + detail::quoted(frame_cell));
      frame_number = static_cast<std::int64_t>(frame_number_real);
    }
    if (!parseDouble(trim(cells[1]), time) || !std::isfinite(time))
      return error.at(name, at, "Time: expected a number, found " + detail::quoted(trim(cells[1])));
    const std::size_t coordinates = cells.size() - 2;
    if (coordinates > 3 * markers)
      return error.at(name, at,
                      "expected 3*" + std::to_string(markers) + " coordinates, found " +
                          std::to_string(coordinates));
    if (first_line) {
      out.firstFrame = frame_number;
      out.xyz.reserve(std::min(max_frames, head.numFrames > 0
                                               ? static_cast<std::size_t>(head.numFrames)
                                               : std::size_t{1}) *
                      markers * 3);
      first_line = false;
    }
    const std::size_t base = out.xyz.size();
    out.xyz.resize(base + 3 * markers, nan);
    for (std::size_t m = 0; 3 * m < coordinates; ++m) {
      double p[3] = {nan, nan, nan};
      bool missing = false;
      for (std::size_t a = 0; a < 3; ++a) {
        const std::size_t c = 2 + 3 * m + a;
        const std::string_view cell = c < cells.size() ? trim(cells[c]) : std::string_view();
        if (isMissingCell(cell)) {
          missing = true;
          continue;
        }
        if (!parseDouble(cell, p[a]))
          return error.at(name, at,
                          "column " + std::to_string(c + 1) + " (" + out.labels[m] + " " +
                              static_cast<char>('X' + a) + "): expected a number, found " +
                              detail::quoted(cell));
        if (!std::isfinite(p[a])) missing = true;
      }
      if (missing) continue;
      for (std::size_t a = 0; a < 3; ++a) out.xyz[base + 3 * m + a] = p[a];
    }
  }
  if (first_line) out.firstFrame = head.origDataStartFrame > 0 ? head.origDataStartFrame : 1;
  if (header != nullptr) *header = std::move(head);
  return true;
}
}  // namespace detail

/// Parses the text of a TRC file.
///
/// Reads the three header lines (PathFileType; DataRate CameraRate NumFrames NumMarkers
/// Units OrigDataRate OrigDataStartFrame OrigNumFrames; their values, matched by key, in any
/// order), the marker-name line (`Frame# Time name<tab><tab><tab>name...`, or one name per
/// cell as some writers do; labels are trimmed and may contain spaces), the X1 Y1 Z1 line,
/// and then one line per frame: `Frame# Time x y z x y z ...`.
/// - A marker is missing in a frame (all three samples NaN) when any of its three cells is
///   blank or NaN, or when the line ends before it (trailing markers may be left out).
/// - Units mm, cm and m (and their spelt-out forms) are kept as "mm", "cm" or "m"; any other
///   unit is an error. Samples stay in the file's units and axes.
/// - `firstFrame` is the Frame# of the first data line. The frame count is the number of
///   data lines; a NumFrames that disagrees with it is not an error (writers that decimate
///   or crop often leave it stale) and is reported in `header` for callers that care.
/// - Line endings may be LF, CRLF or CR, mixed; blank lines are skipped.
///
/// \param text  the whole file
/// \param name  used in error messages: "name:line: what is wrong"
/// \param header  if not null, receives the header values as declared
/// Errors: kiip::fail with "name:line: ...", or tryParseTrc's Status (missing header lines, a
/// non-numeric cell, more coordinates than 3 * NumMarkers, unknown units, a marker-name count that
/// disagrees with NumMarkers). Allocation is bounded by the size of `text`.
///
/// **Example**
/// \code
/// kiip::io::MarkerTrajectories walk = kiip::io::readTrc("walk.trc");
/// Vec3d lasi = walk.point(0, 3) * walk.metresPerUnit();
/// \endcode
inline MarkerTrajectories parseTrc(std::string_view text, std::string_view name = "<memory>",
                                   TrcHeader* header = nullptr) {
  return detail::valueOrFail(MarkerTrajectories(),
                             [&](detail::ParseError& error, MarkerTrajectories& out) {
                               return detail::parseTrc(error, out, text, name, header);
                             });
}

/// parseTrc without exceptions: Ok with the trajectories in `out` (and `*header` filled),
/// or InvalidInput with parseTrc's message (cut to Status::kCapacity - 1 characters) and
/// `out` and `*header` unchanged. The same with -fno-exceptions (docs/errors.md).
[[nodiscard]] inline Status tryParseTrc(MarkerTrajectories& out, std::string_view text,
                                        std::string_view name = "<memory>",
                                        TrcHeader* header = nullptr) noexcept {
  TrcHeader head;
  const Status status =
      detail::statusOf(out, [&](detail::ParseError& error, MarkerTrajectories& t) {
        return detail::parseTrc(error, t, text, name, header != nullptr ? &head : nullptr);
      });
  if (status && header != nullptr) *header = std::move(head);
  return status;
}

namespace detail {
inline bool readTrc(ParseError& error, MarkerTrajectories& out, const std::string& path,
                    TrcHeader* header) {
  std::string text;
  return readTextFile(error, text, path) && parseTrc(error, out, text, path, header);
}
}  // namespace detail

/// Reads a TRC file; see parseTrc. Errors name the path: "walk.trc:7: ...".
inline MarkerTrajectories readTrc(const std::string& path, TrcHeader* header = nullptr) {
  return detail::valueOrFail(MarkerTrajectories(),
                             [&](detail::ParseError& error, MarkerTrajectories& out) {
                               return detail::readTrc(error, out, path, header);
                             });
}

/// readTrc without exceptions, as tryParseTrc (ReaderFailed when the file cannot be read).
[[nodiscard]] inline Status tryReadTrc(MarkerTrajectories& out, const std::string& path,
                                       TrcHeader* header = nullptr) noexcept {
  TrcHeader head;
  const Status status =
      detail::statusOf(out, [&](detail::ParseError& error, MarkerTrajectories& t) {
        return detail::readTrc(error, t, path, header != nullptr ? &head : nullptr);
      });
  if (status && header != nullptr) *header = std::move(head);
  return status;
}

/// Writes `trajectories` as TRC text that parseTrc reads back exactly: labels, rate, first
/// frame, units and every finite sample (numbers are printed in their shortest round-trip
/// form). A marker with any non-finite sample in a frame is written as three empty cells
/// and reads back fully missing; a row whose last marker is missing ends with one more tab,
/// because OpenSim's reader drops a line's final empty cell.
///
/// Layout (OpenSim's): the three header lines, `Frame# Time` with each label followed by
/// two empty cells, `X1 Y1 Z1 ...`, a blank line, then one line per frame with Time =
/// frame index / rate. LF line endings.
/// \param file_name  the name recorded on the PathFileType line
/// Errors (kiip::fail): a rate that is not positive, units other than mm, cm or m, or a
/// label that is empty, has leading or trailing blanks, or contains a tab or line break
/// (it would not read back as the same label).
inline std::string encodeTrc(const MarkerTrajectories& trajectories,
                             std::string_view file_name = "kiip.trc") {
  using detail::appendNumber;
  const MarkerTrajectories& t = trajectories;
  if (!(t.rate > 0.0) || !std::isfinite(t.rate))
    fail("encodeTrc: the rate must be positive and finite, not " + std::to_string(t.rate));
  if (detail::canonicalTrcUnit(t.units) != t.units)
    fail("encodeTrc: units must be mm, cm or m, not " + detail::quoted(t.units));
  for (const std::string& label : t.labels)
    if (label.empty() || detail::trim(label) != label ||
        label.find_first_of("\t\r\n") != std::string::npos)
      fail("encodeTrc: the label " + detail::quoted(label) +
           " would not read back (empty, blanks at an end, or a tab or line break)");
  const std::size_t markers = t.markerCount();
  const std::size_t frames = t.frameCount();
  const std::int64_t frame_count = static_cast<std::int64_t>(frames);
  std::string out;
  out.reserve(256 + markers * 32 + frames * (16 + markers * 3 * 12));
  out += "PathFileType\t4\t(X/Y/Z)\t";
  out += file_name;
  out += "\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
         "OrigDataStartFrame\tOrigNumFrames\n";
  appendNumber(out, t.rate);
  out += '\t';
  appendNumber(out, t.rate);
  out += '\t';
  appendNumber(out, frame_count);
  out += '\t';
  appendNumber(out, markers);
  out += '\t';
  out += t.units;
  out += '\t';
  appendNumber(out, t.rate);
  out += '\t';
  appendNumber(out, t.firstFrame);
  out += '\t';
  appendNumber(out, frame_count);
  out += "\nFrame#\tTime";
  for (const std::string& label : t.labels) {
    out += '\t';
    out += label;
    out += "\t\t";
  }
  out += "\n\t";
  for (std::size_t m = 1; m <= markers; ++m)
    for (char axis : {'X', 'Y', 'Z'}) {
      out += '\t';
      out += axis;
      appendNumber(out, m);
    }
  out += "\n\n";
  for (std::size_t f = 0; f < frames; ++f) {
    appendNumber(out, t.firstFrame + static_cast<std::int64_t>(f));
    out += '\t';
    appendNumber(out, static_cast<double>(f) / t.rate);
    for (std::size_t m = 0; m < markers; ++m) {
      const double* p = &t.xyz[(f * markers + m) * 3];
      const bool valid = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
      for (std::size_t a = 0; a < 3; ++a) {
        out += '\t';
        if (valid) appendNumber(out, p[a]);
      }
    }
    // OpenSim's tokenizer (FileAdapter::tokenize) keeps every empty cell but the last one
    // of a line: a row ending in a missing marker gets one more tab, so that it still
    // counts 2 + 3 x markers cells there (TRCFileAdapter's RowLengthMismatch otherwise).
    if (out.back() == '\t') out += '\t';
    out += '\n';
  }
  return out;
}

/// Writes `trajectories` to `path` as TRC; see encodeTrc. The PathFileType line records
/// the path's file name.
inline void writeTrc(const std::string& path, const MarkerTrajectories& trajectories) {
  detail::writeTextFile(path, encodeTrc(trajectories, detail::fileNameOf(path)));
}

}  // namespace kiip::io
