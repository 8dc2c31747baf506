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
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

/// The header of a TRC text, from the PathFileType line to the coordinate-name line, into
/// `head` and `out` (rate, units, labels; no samples). `Lines` gives lines one by one as
/// LineCursor does (next, number); `text_size` is the size of the whole text, which bounds
/// NumMarkers. False at the first error, recorded in `error`.
template <class Lines>
bool parseTrcHeader(ParseError& error, Lines& lines, std::size_t text_size, std::string_view name,
                    MarkerTrajectories& out, TrcHeader& head) {
  std::string_view line;
  std::vector<std::string_view> cells;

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
  // The keys are copied: the values line may replace the buffer the keys line is in.
  std::vector<std::string> keys;
  trcCells(line, cells);
  keys.assign(cells.begin(), cells.end());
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
  if (head.numMarkers < 0 || static_cast<std::uint64_t>(head.numMarkers) > text_size)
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
  return true;
}

/// The common data line, `Frame#<tab>Time<tab>x<tab>y<tab>z...` with an integer Frame#,
/// plain decimals (scanPlainDecimal) or empty cells, and no more than 3 * `markers`
/// coordinates (empty cells past them allowed), read in one pass without splitting: true
/// with the Frame# in `frame` and all of `row` written (3 * `markers` entries: NaN for a
/// marker with an empty cell, or cut off by the end of the line). False for any other line, whose cells parseTrcRow then reads one by one:
/// it gives the same values for every line this accepts (a cell is a plain decimal here
/// exactly when parseDouble takes its scanPlainDecimal path), and for the rest decides,
/// or names the error. `row` may then be partly written.
inline bool parseTrcRowFast(std::string_view line, std::size_t markers, double* row,
                            std::int64_t& frame) noexcept {
  const char* p = line.data();
  const char* const end = p + line.size();
  // Frame#: at most 18 digits (no overflow), as from_chars reads them.
  const bool negative = p != end && *p == '-';
  if (negative) ++p;
  const char* const digits = p;
  std::uint64_t f = 0;  // unsigned: a longer number wraps (and is refused) instead of overflowing
  while (p != end && static_cast<unsigned>(static_cast<unsigned char>(*p)) - '0' <= 9u)
    f = f * 10 + static_cast<unsigned>(*p++ - '0');
  if (p == digits || p - digits > 18 || p == end || *p != '\t') return false;
  frame = negative ? -static_cast<std::int64_t>(f) : static_cast<std::int64_t>(f);
  double time = 0.0;
  p = scanPlainDecimal(p + 1, end, time);
  if (p == nullptr) return false;
  if (p != end) {
    if (*p != '\t') return false;
    ++p;  // p: the first coordinate cell, or end for a line ending in a tab
  }
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t m = 0;
  for (; m < markers && p != end; ++m) {
    double* const xyz = row + 3 * m;  // written in place; all NaN if the marker is missing
    bool present = true;
    for (int a = 0; a < 3; ++a) {
      if (p == end) {  // the line ends inside this marker
        present = false;
        break;
      }
      if (*p == '\t') {  // an empty cell
        present = false;
        ++p;
        continue;
      }
      p = scanPlainDecimal(p, end, xyz[a]);
      if (p == nullptr) return false;
      if (p != end) {
        if (*p != '\t') return false;
        ++p;
      }
    }
    if (!present) xyz[0] = xyz[1] = xyz[2] = nan;
  }
  for (; m < markers; ++m) row[3 * m] = row[3 * m + 1] = row[3 * m + 2] = nan;  // past the line's end
  // Only tabs may follow (empty cells, dropped at the end of a line).
  for (; p != end; ++p)
    if (*p != '\t') return false;
  return true;
}

/// One data line read cell by cell (split at tabs, each cell trimmed), with every check and
/// its error message: true with the Frame# in `frame` and the markers written to `row`
/// (3 * labels.size() entries, NaN on entry), false with the error in `error`. `line` is
/// not blank.
inline bool parseTrcRow(ParseError& error, std::string_view name, std::size_t at,
                        std::string_view line, std::vector<std::string_view>& cells,
                        const std::vector<std::string>& labels, double* row,
                        std::int64_t& frame) {
  const std::size_t markers = labels.size();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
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
  frame = frame_number;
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
                        "column " + std::to_string(c + 1) + " (" + labels[m] + " " +
                            static_cast<char>('X' + a) + "): expected a number, found " +
                            detail::quoted(cell));
      if (!std::isfinite(p[a])) missing = true;
    }
    if (missing) continue;
    for (std::size_t a = 0; a < 3; ++a) row[3 * m + a] = p[a];
  }
  return true;
}

/// The next frame of a TRC text after its header: blank lines skipped, the line read into
/// `row` (3 * labels.size() entries, all overwritten: NaN where missing) and its Frame#
/// into `frame`. 1 for a frame, 0 at the end of the text, -1 for an error (in `error`).
template <class Lines>
int nextTrcRow(ParseError& error, Lines& lines, std::string_view name,
               std::vector<std::string_view>& cells, const std::vector<std::string>& labels,
               double* row, std::int64_t& frame) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t markers = labels.size();
  std::string_view line;
  while (lines.next(line)) {
    if (line.empty()) continue;
    if (parseTrcRowFast(line, markers, row, frame)) return 1;
    if (trim(line).empty()) continue;
    std::fill(row, row + 3 * markers, nan);
    return parseTrcRow(error, name, lines.number(), line, cells, labels, row, frame) ? 1 : -1;
  }
  return 0;
}

/// parseTrc's parse of the text `lines` gives (a whole text of `text_size` bytes), into
/// `out`; false at the first error, recorded in `error`.
template <class Lines>
bool parseTrcLines(ParseError& error, MarkerTrajectories& out, Lines& lines,
                   std::size_t text_size, std::string_view name, TrcHeader* header) {
  TrcHeader head;
  if (!parseTrcHeader(error, lines, text_size, name, out, head)) return false;
  const std::size_t markers = out.labels.size();
  const std::size_t width = 3 * markers;
  // Each frame line holds at least "1\t0\n": a bound on how many frames the rest can hold.
  const std::size_t max_frames = lines.remaining() / 4 + 1;
  std::vector<std::string_view> cells;
  // Each line is parsed into `row` (small, stays in the cache) and then copied to its place
  // in out.xyz with stores that bypass the cache (SSE2): the samples are written once and
  // not read here, and would otherwise push the file's blocks out of the cache.
  std::vector<double> row(width);
  std::size_t frames = 0;
  for (;;) {
    std::int64_t frame = 0;
    const int got = nextTrcRow(error, lines, name, cells, out.labels, row.data(), frame);
    if (got <= 0) {
#if defined(__SSE2__)
      _mm_sfence();  // the streamed stores ordered before anything after the parse
#endif
      if (got < 0) return false;
      break;
    }
    if (frames == 0) {
      out.firstFrame = frame;
      out.xyz.reserve(std::min(max_frames, head.numFrames > 0 ? static_cast<std::size_t>(head.numFrames)
                                                               : std::size_t{1}) * width);
    }
    out.xyz.resize((frames + 1) * width);
    if (width > 0) {
      double* const to = out.xyz.data() + frames * width;
#if defined(__SSE2__)
      std::size_t i = 0;
      if ((reinterpret_cast<std::uintptr_t>(to) & 15) != 0) {
        to[0] = row[0];
        i = 1;
      }
      for (; i + 2 <= width; i += 2) _mm_stream_pd(to + i, _mm_loadu_pd(row.data() + i));
      for (; i < width; ++i) to[i] = row[i];
#else
      std::copy(row.begin(), row.end(), to);
#endif
    }
    ++frames;
  }
  if (frames == 0) out.firstFrame = head.origDataStartFrame > 0 ? head.origDataStartFrame : 1;
  if (header != nullptr) *header = std::move(head);
  return true;
}

/// parseTrc's parse, into `out`; false at the first error, recorded in `error`.
inline bool parseTrc(ParseError& error, MarkerTrajectories& out, std::string_view text,
                     std::string_view name, TrcHeader* header) {
  LineCursor lines(text);
  return parseTrcLines(error, out, lines, text.size(), name, header);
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

/// The lines of a file as LineCursor gives those of a text (the same lines and numbers,
/// whatever the line endings), read in blocks of about 256 KiB into one buffer that is
/// reused: a TRC file is parsed while its bytes are in the cache, and never held whole.
/// A line returned by next() stays valid until the next call. A file whose size cannot be
/// found (a pipe) is read whole first.
class TextFileLines {
 public:
  TextFileLines() = default;
  TextFileLines(const TextFileLines&) = delete;
  TextFileLines& operator=(const TextFileLines&) = delete;
  TextFileLines(TextFileLines&& other) noexcept { *this = std::move(other); }
  TextFileLines& operator=(TextFileLines&& other) noexcept {
    if (this != &other) {
      close();
      file_ = std::exchange(other.file_, nullptr);
      path_ = std::move(other.path_);
      buffer_ = std::move(other.buffer_);
      filled_ = other.filled_;
      cut_ = other.cut_;
      consumed_ = other.consumed_;
      size_ = other.size_;
      lines_before_ = other.lines_before_;
      eof_ = other.eof_;
      failed_ = other.failed_;
      cursor_ = other.cursor_;
    }
    return *this;
  }
  ~TextFileLines() { close(); }

  /// Opens `path` and reads its first block: false with ReaderFailed in `error` (the
  /// messages of readTextFile) when it cannot be opened or read.
  bool open(ParseError& error, const std::string& path) {
    close();
    path_ = path;
    file_ = std::fopen(path.c_str(), "rb");
    if (file_ == nullptr) return error.io("cannot open '", path, "' for reading");
    bool sized = false;
    if (std::fseek(file_, 0, SEEK_END) == 0) {
      const long size = std::ftell(file_);
      if (size >= 0 && std::fseek(file_, 0, SEEK_SET) == 0) {
        size_ = static_cast<std::size_t>(size);
        sized = true;
      }
    }
    buffer_.resize(kBlock);
    if (!sized) {  // read it all: the size bounds what the header may declare
      while (!eof_ && !failed_) {
        if (filled_ == buffer_.size()) buffer_.resize(2 * buffer_.size());
        fill();
      }
      size_ = filled_;
    } else {
      fill();
    }
    if (failed_) return error.io("cannot read '", path, "'");
    cut_ = safeCut();
    cursor_ = LineCursor(std::string_view(buffer_.data(), cut_));
    return true;
  }

  /// The next line, or false at the end of the file (or at a read error: see failed()).
  bool next(std::string_view& line) {
    while (!cursor_.next(line))
      if (!refill()) return false;
    return true;
  }
  /// The 1-based number of the line next() returned last.
  [[nodiscard]] std::size_t number() const noexcept { return lines_before_ + cursor_.number(); }
  /// Bytes not read yet (of the size the file had when opened).
  [[nodiscard]] std::size_t remaining() const noexcept {
    const std::size_t read = consumed_ + cut_ - cursor_.remaining();
    return read < size_ ? size_ - read : 0;
  }
  /// The file's size when opened.
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  /// Whether reading failed (next() then returned false early).
  [[nodiscard]] bool failed() const noexcept { return failed_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  static constexpr std::size_t kBlock = std::size_t{1} << 18;

  void close() noexcept {
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
  }
  // Appends what one read gives to the buffer's free space.
  void fill() {
    if (eof_ || failed_ || file_ == nullptr) return;
    const std::size_t want = buffer_.size() - filled_;
    const std::size_t got = std::fread(buffer_.data() + filled_, 1, want, file_);
    filled_ += got;
    if (got < want) {
      if (std::ferror(file_) != 0) failed_ = true;
      else eof_ = true;
    }
  }
  // The end of the buffer's whole lines: after the last line break whose line ending is
  // known to be complete (a final '\r' may be the first half of "\r\n"); all of it at the
  // end of the file.
  [[nodiscard]] std::size_t safeCut() const noexcept {
    if (eof_ || failed_) return filled_;
    for (std::size_t i = filled_; i > 0; --i) {
      const char c = buffer_[i - 1];
      if (c == '\n' || (c == '\r' && i < filled_)) return i;
    }
    return 0;
  }
  // Moves the bytes after the lines read to the front and reads more, until whole lines
  // (or the end of the file) are in; false when nothing is left.
  bool refill() {
    if (eof_ || failed_) return false;
    lines_before_ += cursor_.number();
    const std::size_t keep = filled_ - cut_;
    if (keep > 0) std::memmove(buffer_.data(), buffer_.data() + cut_, keep);
    consumed_ += cut_;
    filled_ = keep;
    cut_ = 0;
    while (cut_ == 0 && !eof_ && !failed_) {
      if (filled_ == buffer_.size()) buffer_.resize(2 * buffer_.size());  // a long line
      fill();
      cut_ = safeCut();
    }
    if (failed_) cut_ = 0;
    cursor_ = LineCursor(std::string_view(buffer_.data(), cut_));
    return cut_ > 0;
  }

  std::FILE* file_ = nullptr;
  std::string path_;
  std::vector<char> buffer_;
  std::size_t filled_ = 0;    // bytes of the file in buffer_
  std::size_t cut_ = 0;       // buffer_[0, cut_) holds whole lines, walked by cursor_
  std::size_t consumed_ = 0;  // bytes of the file before buffer_[0]
  std::size_t size_ = 0;
  std::size_t lines_before_ = 0;  // lines of the file before buffer_[0]
  bool eof_ = false;
  bool failed_ = false;
  LineCursor cursor_{std::string_view()};
};

inline bool readTrc(ParseError& error, MarkerTrajectories& out, const std::string& path,
                    TrcHeader* header) {
  TextFileLines lines;
  if (!lines.open(error, path)) return false;
  TrcHeader head;
  const bool parsed =
      parseTrcLines(error, out, lines, lines.size(), path, header != nullptr ? &head : nullptr);
  // A read error cuts the text short: report it, not what the cut made of the text.
  if (lines.failed()) return error.io("cannot read '", path, "'");
  if (parsed && header != nullptr) *header = std::move(head);
  return parsed;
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

/// Reads a TRC file frame by frame in constant memory (one block of the file at a time, as
/// readTrc reads it): the header lines are parsed on construction, then each next() reads
/// one data line, with readTrc's rules, values and error messages throughout.
class TrcStreamReader {
 public:
  /// Opens `path` and reads its header; errors (kiip::fail) as readTrc's.
  explicit TrcStreamReader(const std::string& path) {
    detail::ParseError error;
    if (!open(error, path)) fail(error.message());
  }

  /// The constructor without exceptions: Ok with the reader in `out`, or readTrc's Status
  /// (ReaderFailed when the file cannot be opened or read, else InvalidInput) with `out`
  /// unchanged. The same with -fno-exceptions. next() still reports a bad line through
  /// kiip::fail.
  [[nodiscard]] static Status tryOpen(std::optional<TrcStreamReader>& out, const std::string& path) noexcept {
    return detail::statusOf([&](detail::ParseError& error) {
      TrcStreamReader reader{Unopened{}};
      if (!reader.open(error, path)) return false;
      out.emplace(std::move(reader));
      return true;
    });
  }

  /// The header as declared (NumFrames may be stale: the data lines decide).
  [[nodiscard]] const TrcHeader& header() const noexcept { return header_; }
  /// The marker labels, in column order.
  [[nodiscard]] const std::vector<std::string>& labels() const noexcept { return layout_.labels; }
  [[nodiscard]] std::size_t markerCount() const noexcept { return layout_.labels.size(); }
  /// DataRate, frames per second.
  [[nodiscard]] double rate() const noexcept { return layout_.rate; }
  /// "mm", "cm" or "m", as readTrc normalises them.
  [[nodiscard]] const std::string& units() const noexcept { return layout_.units; }

  /// \brief Reads the next frame (blank lines are skipped).
  /// \param xyz  3 * markerCount() entries: marker i at xyz[3 i .. 3 i + 2], in units(), NaN
  ///             where missing (the layout of MarkerTrajectories::xyz)
  /// \return false at the end of the file (xyz untouched). A bad line, or a read error,
  /// fails through kiip::fail with readTrc's message ("walk.trc:9: ..."). Allocation-free
  /// after construction unless a line is longer than any before it.
  bool next(std::span<double> xyz) {
    if (xyz.size() != row_.size())
      fail(lines_.path() + ": next() needs " + std::to_string(row_.size()) + " coordinates, got " +
           std::to_string(xyz.size()));
    detail::ParseError error;
    std::int64_t frame = 0;
    const int got = detail::nextTrcRow(error, lines_, lines_.path(), cells_, layout_.labels, row_.data(), frame);
    if (lines_.failed()) fail("cannot read '" + lines_.path() + "'");
    if (got < 0) fail(error.message());
    if (got == 0) return false;
    std::copy(row_.begin(), row_.end(), xyz.begin());
    frame_number_ = frame;
    ++frame_;
    return true;
  }

  /// The Frame# of the line next() read last (0 before the first).
  [[nodiscard]] std::int64_t frameNumber() const noexcept { return frame_number_; }
  /// How many frames next() has read.
  [[nodiscard]] std::size_t frameIndex() const noexcept { return frame_; }

 private:
  struct Unopened {};
  explicit TrcStreamReader(Unopened) noexcept {}
  bool open(detail::ParseError& error, const std::string& path) {
    if (!lines_.open(error, path)) return false;
    const bool parsed = detail::parseTrcHeader(error, lines_, lines_.size(), path, layout_, header_);
    if (lines_.failed()) return error.io("cannot read '", path, "'");
    if (!parsed) return false;
    row_.assign(3 * layout_.labels.size(), 0.0);
    return true;
  }

  detail::TextFileLines lines_;
  MarkerTrajectories layout_;  // rate, units and labels; no samples
  TrcHeader header_;
  std::vector<double> row_;               // the line being read
  std::vector<std::string_view> cells_;   // the cell-by-cell parse's scratch
  std::int64_t frame_number_ = 0;
  std::size_t frame_ = 0;
};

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
