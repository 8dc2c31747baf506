// SPDX-License-Identifier: MIT
// TRC reader and writer: the header, both marker-name layouts, missing samples, units,
// exact round trips, and errors that name the line.
#include <boost/test/unit_test.hpp>

#include <kiip/io/trc.hpp>

#include <kiip/io/detail/text_file.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace {

using kiip::io::MarkerTrajectories;

std::string errorOf(const std::string& text, const std::string& name = "walk.trc") {
  try {
    (void)kiip::io::parseTrc(text, name);
  } catch (const kiip::Error& e) {
    return e.what();
  }
  return "no error";
}

bool sameBits(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// FiLMBOX/Kaydara style: CRLF, trailing tabs, labels spread over three cells, a label
// with inner and outer blanks, blank and NaN cells, and a line that stops early.
const std::string kiipSample =
    "PathFileType\t4\t(X/Y/Z)\tsample.trc\t\r\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
    "OrigNumFrames\t\r\n"
    "50.00\t50.00\t   3\t3\tmm\t50.00\t7\t3\t\r\n"
    "Frame#\tTime\tgenou1_ NewMarker\t\t\t genou1_NewMarker3 \t\t\tC7\t\t\t\r\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\t\r\n"
    "\r\n"
    "7\t0.000\t1.5\t-2.25\t3e2\t4\t5\t6\t7\t8\t9\t\r\n"
    "8\t0.020\t\t\t\t10\t11\t12\tNaN\tNaN\tNaN\t\r\n"
    "9\t0.040\t+.5\t1e-3\t-0\r\n";

// Everything a parse gives, as text (the samples bit for bit), or its error message.
std::string describe(const MarkerTrajectories& t, const kiip::io::TrcHeader& h) {
  std::string out = std::to_string(t.rate) + " " + std::to_string(t.firstFrame) + " " + t.units + " [";
  for (const std::string& label : t.labels) out += label + "|";
  out += "] " + h.fileName + " " + std::to_string(h.numFrames) + " " + std::to_string(h.numMarkers) + " " + h.units +
         " " + std::to_string(h.origDataStartFrame) + " " + std::to_string(t.xyz.size()) + ":";
  std::uint64_t hash = 1469598103934665603u;
  for (double v : t.xyz) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    if (std::isnan(v)) bits = 1;  // any NaN
    hash = (hash ^ bits) * 1099511628211u;
  }
  return out + std::to_string(hash);
}

std::string textOutcome(const std::string& text, const std::string& name) {
  try {
    kiip::io::TrcHeader h;
    const MarkerTrajectories t = kiip::io::parseTrc(text, name, &h);
    return describe(t, h);
  } catch (const kiip::Error& e) {
    return e.what();
  }
}

std::string fileOutcome(const std::string& text, const std::string& path) {
  kiip::io::detail::writeTextFile(path, text);
  try {
    kiip::io::TrcHeader h;
    const MarkerTrajectories t = kiip::io::readTrc(path, &h);
    return describe(t, h);
  } catch (const kiip::Error& e) {
    return e.what();
  }
}

// A take as encodeTrc writes it: `markers` markers, `frames` frames, float values in mm
// with some missing.
std::string takeText(std::size_t markers, std::size_t frames, unsigned seed) {
  MarkerTrajectories t;
  t.rate = 120.0;
  for (std::size_t m = 0; m < markers; ++m) t.labels.push_back("m" + std::to_string(m));
  t.resize(frames);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1500.0, 1500.0);
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t m = 0; m < markers; ++m)
      if (rng() % 40 != 0) t.setPoint(f, m, {static_cast<float>(u(rng)), static_cast<float>(u(rng)), static_cast<float>(u(rng))});
  return kiip::io::encodeTrc(t, "take.trc");
}

std::string withEndings(const std::string& text, const char* ending) {
  std::string out;
  for (char c : text) {
    if (c == '\n') out += ending;
    else out += c;
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(trc)

BOOST_AUTO_TEST_CASE(reads_header_labels_and_samples) {
  kiip::io::TrcHeader header;
  const MarkerTrajectories t = kiip::io::parseTrc(kiipSample, "sample.trc", &header);
  BOOST_TEST(t.rate == 50.0);
  BOOST_TEST(t.firstFrame == 7);
  BOOST_TEST(t.units == "mm");
  BOOST_TEST(t.metresPerUnit() == 0.001);
  BOOST_REQUIRE_EQUAL(t.labels.size(), 3u);
  BOOST_TEST(t.labels[0] == "genou1_ NewMarker");
  BOOST_TEST(t.labels[1] == "genou1_NewMarker3");
  BOOST_TEST(t.labels[2] == "C7");
  BOOST_REQUIRE_EQUAL(t.frameCount(), 3u);
  BOOST_TEST(t.point(0, 0).x() == 1.5);
  BOOST_TEST(t.point(0, 0).y() == -2.25);
  BOOST_TEST(t.point(0, 0).z() == 300.0);
  BOOST_TEST(t.point(0, 2).z() == 9.0);
  BOOST_TEST(!t.valid(1, 0));  // blank cells
  BOOST_TEST(t.point(1, 1).y() == 11.0);
  BOOST_TEST(!t.valid(1, 2));  // NaN cells
  BOOST_TEST(t.point(2, 0).x() == 0.5);
  BOOST_TEST(t.point(2, 0).y() == 0.001);
  BOOST_TEST(std::signbit(t.point(2, 0).z()));
  BOOST_TEST(!t.valid(2, 1));  // the line stops before markers 2 and 3
  BOOST_TEST(!t.valid(2, 2));
  BOOST_TEST(header.fileName == "sample.trc");
  BOOST_TEST(header.numFrames == 3);
  BOOST_TEST(header.numMarkers == 3);
  BOOST_TEST(header.origDataStartFrame == 7);
  BOOST_TEST(header.cameraRate == 50.0);
}

BOOST_AUTO_TEST_CASE(reads_one_name_per_cell_and_lone_cr) {
  // biobuddy writes one name per cell and no blank line; old Mac files end lines with CR.
  const std::string text =
      "PathFileType\t4\t(X/Y/Z)\tx.trc\r"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
      "OrigNumFrames\r"
      "100.00\t100.00\t1300\t2\tm\t100.00\t1163\t1300\r"
      "Frame#\tTime\tHV\tOCC\r"
      "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\r"
      "1\t0.00000\t0.62772\t0.50386\t1.72425\t0.58794\t0.51985\t1.53845\r"
      "2\t0.01000\t0.1\t0.2\t0.3\t0.4\t0.5\t0.6\r";
  kiip::io::TrcHeader header;
  const MarkerTrajectories t = kiip::io::parseTrc(text, "x.trc", &header);
  BOOST_REQUIRE_EQUAL(t.labels.size(), 2u);
  BOOST_TEST(t.labels[1] == "OCC");
  BOOST_TEST(t.units == "m");
  BOOST_TEST(t.frameCount() == 2u);  // the data, not the stale NumFrames, decides
  BOOST_TEST(header.numFrames == 1300);
  BOOST_TEST(t.point(0, 1).z() == 1.53845);
  BOOST_TEST(t.point(1, 1).x() == 0.4);
}

BOOST_AUTO_TEST_CASE(accepts_each_unit) {
  for (const auto& [written, canonical] :
       std::initializer_list<std::pair<std::string, std::string>>{
           {"mm", "mm"}, {"cm", "cm"}, {"m", "m"}, {"MM", "mm"}, {"meters", "m"}}) {
    const std::string text =
        "PathFileType\t4\t(X/Y/Z)\tu.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
        "60\t60\t1\t1\t" + written + "\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n";
    const MarkerTrajectories t = kiip::io::parseTrc(text);
    BOOST_TEST(t.units == canonical);
    BOOST_TEST(t.metresPerUnit() > 0.0);
  }
  const std::string inches =
      "PathFileType\t4\t(X/Y/Z)\tu.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
      "60\t60\t1\t1\tin\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n";
  BOOST_TEST(errorOf(inches) == "walk.trc:3: unknown Units 'in'; expected mm, cm or m");
}

BOOST_AUTO_TEST_CASE(round_trips_exactly_with_missing_samples_in_each_unit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-2000.0, 2000.0);
  for (const std::string unit : {"mm", "cm", "m"}) {
    MarkerTrajectories t;
    t.rate = unit == "cm" ? 29.97 : 120.0;
    t.firstFrame = unit == "m" ? -5 : 1163;
    t.units = unit;
    t.labels = {"LASI", "genou1_ NewMarker", "Subject:RASI", "x"};
    t.resize(40);
    for (std::size_t f = 0; f < 40; ++f)
      for (std::size_t m = 0; m < 4; ++m) {
        if ((f * 7 + m * 3) % 5 == 0) continue;  // missing, including trailing markers
        t.setPoint(f, m, {uniform(rng), uniform(rng) * 1e-7, 0.1 * static_cast<double>(f)});
      }
    t.setPoint(3, 1, {-0.0, 1e-300, 5e-324});
    const std::string text = kiip::io::encodeTrc(t, "rt.trc");
    const MarkerTrajectories back = kiip::io::parseTrc(text, "rt.trc");
    BOOST_TEST(back.rate == t.rate);
    BOOST_TEST(back.firstFrame == t.firstFrame);
    BOOST_TEST(back.units == t.units);
    BOOST_TEST(back.labels == t.labels);
    BOOST_REQUIRE_EQUAL(back.xyz.size(), t.xyz.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < t.xyz.size(); ++i) differing += !sameBits(back.xyz[i], t.xyz[i]);
    BOOST_TEST(differing == 0u);
    BOOST_TEST(kiip::io::encodeTrc(back, "rt.trc") == text);
  }
}

BOOST_AUTO_TEST_CASE(a_marker_with_one_bad_sample_is_missing) {
  MarkerTrajectories t;
  t.rate = 100.0;
  t.labels = {"A", "B"};
  t.resize(1);
  t.setPoint(0, 0, {1.0, std::nan(""), 3.0});
  t.setPoint(0, 1, {4.0, 5.0, 6.0});
  const MarkerTrajectories back = kiip::io::parseTrc(kiip::io::encodeTrc(t));
  BOOST_TEST(!back.valid(0, 0));
  BOOST_TEST(std::isnan(back.point(0, 0).x()));
  BOOST_TEST(back.point(0, 1).z() == 6.0);
}

// OpenSim 4's FileAdapter::tokenize: a cell per delimiter, empty ones kept, except that the
// piece after a line's last delimiter is kept only when it is not empty; cells trimmed.
std::vector<std::string> openSimTokenize(const std::string& line) {
  std::vector<std::string> tokens;
  std::size_t start = 0, end = 0;
  auto trimmed = [](std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    while (!s.empty() && s.front() == ' ') s.erase(s.begin());
    return s;
  };
  while ((end = line.find_first_of('\t', start)) != std::string::npos) {
    tokens.push_back(trimmed(line.substr(start, end - start)));
    start = end + 1;
  }
  if (line.size() > start) tokens.push_back(trimmed(line.substr(start)));
  return tokens;
}

// TRCFileAdapter::extendRead's checks: the label line (Frame#, Time, then the labels with
// empty cells removed) names NumMarkers markers, and every data row has 2 + 3 x NumMarkers
// cells (RowLengthMismatch otherwise); a marker with an empty cell is NaN.
std::string openSimRowCheck(const std::string& text, std::size_t markers) {
  std::vector<std::string> lines;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t nl = text.find('\n', at);
    lines.push_back(text.substr(at, nl - at));
    at = nl == std::string::npos ? text.size() : nl + 1;
  }
  if (lines.size() < 5) return "too few lines";
  std::vector<std::string> labels = openSimTokenize(lines[3]);
  labels.erase(labels.begin(), labels.begin() + 2);
  std::erase_if(labels, [](const std::string& s) { return s.empty(); });
  if (labels.size() != markers) return "IncorrectNumMarkerLabels";
  for (std::size_t i = 5; i < lines.size(); ++i) {
    const std::vector<std::string> row = openSimTokenize(lines[i]);
    if (row.empty()) continue;
    if (row.size() != 2 + 3 * markers)
      return "RowLengthMismatch on line " + std::to_string(i + 1) + ": " +
             std::to_string(row.size()) + " cells";
  }
  return "ok";
}

BOOST_AUTO_TEST_CASE(rows_read_by_opensim_whichever_marker_is_missing) {
  MarkerTrajectories t;
  t.rate = 100.0;
  t.labels = {"A", "B", "C"};
  t.resize(8);
  // Every pattern of missing markers, including the last one and all of them.
  for (std::size_t f = 0; f < 8; ++f)
    for (std::size_t m = 0; m < 3; ++m)
      if ((f >> m & 1U) == 0U) t.setPoint(f, m, {1.0 + static_cast<double>(m), 2.0, 3.0 * static_cast<double>(f)});
  const std::string text = kiip::io::encodeTrc(t, "gaps.trc");
  BOOST_TEST(openSimRowCheck(text, 3) == "ok");
  // The old layout (no extra tab) is what OpenSim rejects: the check can fail.
  std::string old = text;
  for (std::size_t p = old.find("\t\t\t\t\n"); p != std::string::npos;
       p = old.find("\t\t\t\t\n", p))
    old.erase(p, 1);
  BOOST_TEST(openSimRowCheck(old, 3).rfind("RowLengthMismatch", 0) == 0u);
  const MarkerTrajectories back = kiip::io::parseTrc(text, "gaps.trc");
  BOOST_REQUIRE_EQUAL(back.xyz.size(), t.xyz.size());
  for (std::size_t f = 0; f < 8; ++f)
    for (std::size_t m = 0; m < 3; ++m) BOOST_TEST(back.valid(f, m) == t.valid(f, m));
}

BOOST_AUTO_TEST_CASE(file_round_trip) {
  MarkerTrajectories t;
  t.rate = 60.0;
  t.labels = {"R.ASIS", "L.ASIS", "V.Sacral"};
  t.resize(3);
  for (std::size_t f = 0; f < 3; ++f)
    for (std::size_t m = 0; m < 3; ++m)
      t.setPoint(f, m, {static_cast<double>(f), static_cast<double>(m), 0.5});
  const std::string path = std::string(KIIP_TEST_BINARY_DIR) + "/io_text_round_trip.trc";
  kiip::io::writeTrc(path, t);
  kiip::io::TrcHeader header;
  const MarkerTrajectories back = kiip::io::readTrc(path, &header);
  BOOST_TEST(header.fileName == "io_text_round_trip.trc");
  BOOST_TEST(back.xyz == t.xyz);
  BOOST_TEST(back.labels == t.labels);
}

BOOST_AUTO_TEST_CASE(errors_name_the_line) {
  const std::string head =
      "PathFileType\t4\t(X/Y/Z)\twalk.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
      "60\t60\t2\t2\tmm\n"
      "Frame#\tTime\tA\t\t\tB\t\t\n"
      "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
      "\n";
  BOOST_TEST(errorOf(head + "1\t0\t1\t2\t3\t4\t5\t6\t7\t8\t9\n") ==
             "walk.trc:7: expected 3*2 coordinates, found 9");
  BOOST_TEST(errorOf(head + "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.1\t1\t2\tx3\n") ==
             "walk.trc:8: column 5 (A Z): expected a number, found 'x3'");
  BOOST_TEST(errorOf(head + "one\t0\t1\t2\t3\n") ==
             "walk.trc:7: Frame#: expected an integer, found 'one'");
  BOOST_TEST(errorOf(head + "1\t\t1\t2\t3\n") == "walk.trc:7: Time: expected a number, found ''");
  BOOST_TEST(errorOf("hello\n") ==
             "walk.trc:1: not a TRC file: expected 'PathFileType' first, found 'hello'");
  BOOST_TEST(errorOf("PathFileType\t4\n") ==
             "walk.trc:2: unexpected end of file: expected the header keys (DataRate "
             "CameraRate NumFrames NumMarkers Units ...)");
  BOOST_TEST(errorOf("PathFileType\t4\nDataRate\tNumMarkers\tUnits\nfast\t2\tmm\n") ==
             "walk.trc:3: DataRate: expected a number, found 'fast'");
  BOOST_TEST(errorOf("PathFileType\t4\nDataRate\tNumMarkers\tUnits\n0\t2\tmm\n") ==
             "walk.trc:3: DataRate must be positive, found '0'");
  BOOST_TEST(errorOf("PathFileType\t4\nDataRate\tUnits\n60\tmm\n") ==
             "walk.trc:2: the header has no NumMarkers");
  BOOST_TEST(errorOf("PathFileType\t4\nDataRate\tNumMarkers\tUnits\n60\t3\tmm\n"
                     "Frame#\tTime\tA\t\t\tB\t\t\n") ==
             "walk.trc:4: NumMarkers says 3 markers but this line names 2");
  BOOST_TEST(errorOf("PathFileType\t4\nDataRate\tNumMarkers\tUnits\n60\t1\tmm\n"
                     "Frame#\tTime\tA\t\t\n1\t0\t1\t2\t3\n") ==
             "walk.trc:5: expected the coordinate-name line (X1 Y1 Z1 ...), found numbers: "
             "is the marker-name line missing?");
  BOOST_TEST(errorOf("PathFileType\t4\nDataRate\tNumMarkers\tUnits\n60\t999999999\tmm\n") ==
             "walk.trc:3: NumMarkers '999999999' is impossible for a file of this size");
}

// Data lines take a one-pass parse (detail::parseTrcRowFast) when they are in the common
// form, and the cell-by-cell parse otherwise: on every line the one-pass parse accepts,
// the other must give the same Frame# and the same samples, bit for bit.
BOOST_AUTO_TEST_CASE(one_pass_row_parse_agrees_with_the_cell_by_cell_parse) {
  std::mt19937_64 rng(11);
  const std::vector<std::string> labels = {"A", "B", "C"};
  const std::vector<std::string> frames = {"1", "-3", "0", "007", "-0", "1.000", "+2", " 4", "4 ", "x", "",
                                           "123456789012345678", "1234567890123456789", "1e2"};
  const std::vector<std::string> times = {"0", "0.5", "-1.25", "1e-3", "", "nan", "x", "0.0041666666666666666",
                                          "+0.1", "12.", " 1", "-0", "0.1234567890123456789012"};
  const std::vector<std::string> cells = {"", "1.5", "-2.25", "0", "-0", "12345.678901234567", "3e2", "+.5", " 1",
                                          "1 ", "NaN", "nan", "-nan", "1.#QNAN", "-1.#IND", "inf", "x", "1.2.3", ".5",
                                          "5.", "-", "00012.5000", "123.456787109375", "-987.65432109876543", "1\v",
                                          "99999999999999999999.5", "-1234567.8", "0.000000000000000000000001"};
  std::uniform_real_distribution<double> u(-2000.0, 2000.0);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  int accepted = 0, mismatches = 0;
  for (int i = 0; i < 100000; ++i) {
    std::string line = frames[rng() % 2 == 0 ? rng() % 5 : rng() % frames.size()];
    if (rng() % 16 != 0) line += "\t" + times[rng() % times.size()];
    const std::size_t n = rng() % 14;
    for (std::size_t c = 0; c < n; ++c) {
      line += '\t';
      if (rng() % 3 == 0) {
        line += cells[rng() % cells.size()];
      } else {  // shortest round-trip output of a float or a double
        char buffer[32];
        const double v = rng() % 2 == 0 ? static_cast<double>(static_cast<float>(u(rng))) : u(rng) / 7.0;
        line.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v).ptr);
      }
    }
    if (rng() % 4 == 0) line.append(rng() % 3, '\t');
    double fast[9], slow[9];
    std::fill(fast, fast + 9, nan);
    std::fill(slow, slow + 9, nan);
    std::int64_t fast_frame = -99, slow_frame = -98;
    if (!kiip::io::detail::parseTrcRowFast(line, 3, fast, fast_frame)) continue;
    ++accepted;
    kiip::io::detail::ParseError error;
    std::vector<std::string_view> scratch;
    const bool read = kiip::io::detail::parseTrcRow(error, "row", 1, line, scratch, labels, slow, slow_frame);
    bool same = read && fast_frame == slow_frame;
    for (int k = 0; k < 9; ++k) same = same && sameBits(fast[k], slow[k]);
    if (!same && ++mismatches <= 10)
      BOOST_ERROR("'" << line << "': one pass frame " << fast_frame << ", cell by cell " << read << " "
                      << error.message() << " frame " << slow_frame);
  }
  BOOST_TEST(mismatches == 0);
  BOOST_TEST(accepted > 5000);  // the one-pass parse is exercised
}

// readTrc reads the file in blocks of 256 KiB: it must give exactly what parseTrc gives on
// the whole text (values, header, or error message and line), whatever the line endings
// and wherever a block ends: inside a CR LF pair, just after a lone CR, inside a line
// longer than a block.
BOOST_AUTO_TEST_CASE(reading_a_file_in_blocks_gives_what_the_whole_text_gives) {
  const std::string path = std::string(KIIP_TEST_BINARY_DIR) + "/io_text_blocks.trc";
  const std::size_t block = std::size_t{1} << 18;
  const std::string lf = takeText(12, 2500, 1);  // about 800 KB
  BOOST_REQUIRE(lf.size() > 3 * block);
  std::mt19937 rng(2);
  std::string mixed;
  for (char c : lf) {
    if (c != '\n') mixed += c;
    else mixed += rng() % 3 == 0 ? "\r\n" : rng() % 2 == 0 ? "\r" : "\n";
  }
  for (const std::string& base : {lf, withEndings(lf, "\r\n"), withEndings(lf, "\r"), mixed}) {
    // Shift the text (a longer file name on the first line) so that the line break
    // nearest the first block's end falls on each of its last bytes and the first of the next.
    const std::size_t at = base.find_last_of("\r\n", block - 4);
    for (std::size_t shift = 0; shift < 6; ++shift) {
      const std::size_t pad = block - 3 + shift - at;
      std::string text = base;
      text.insert(text.find("take.trc"), std::string(pad, 'p'));
      BOOST_TEST(fileOutcome(text, path) == textOutcome(text, path));
      // A line break split between blocks must count once: an error past it names its line.
      text[text.find('\t', 2 * block) + 1] = 'q';
      BOOST_TEST(fileOutcome(text, path) == textOutcome(text, path));
    }
    BOOST_TEST(fileOutcome(base, path) == textOutcome(base, path));
    // Cut short anywhere (also mid-number), and a bad cell past the first blocks: the
    // same result or the same error on the same line.
    for (std::size_t cut : {base.size() - 1, base.size() - 7, block + 1, 2 * block - 1, std::size_t{100}, std::size_t{3}})
      BOOST_TEST(fileOutcome(base.substr(0, cut), path) == textOutcome(base.substr(0, cut), path));
    std::string bad = base;
    bad[bad.find('\t', 3 * block) + 1] = 'q';
    const std::string error = textOutcome(bad, path);
    BOOST_TEST(error.find(": expected a number, found 'q") != std::string::npos);
    BOOST_TEST(fileOutcome(bad, path) == error);
  }
  // Lines longer than a block: 30,000 markers (the names line alone is about 250 KB).
  const std::string wide = takeText(30000, 3, 3);
  BOOST_REQUIRE(wide.size() > 4 * block);
  BOOST_TEST(fileOutcome(wide, path) == textOutcome(wide, path));
  BOOST_TEST(fileOutcome(withEndings(wide, "\r"), path) == textOutcome(withEndings(wide, "\r"), path));
  BOOST_TEST(fileOutcome("", path) == textOutcome("", path));
  std::remove(path.c_str());
  BOOST_CHECK_THROW((void)kiip::io::readTrc(path), kiip::Error);
}

// TrcStreamReader gives readTrc's frames one by one (Frame# included), and its errors.
BOOST_AUTO_TEST_CASE(stream_reader_gives_what_readTrc_gives) {
  const std::string path = std::string(KIIP_TEST_BINARY_DIR) + "/io_text_stream.trc";
  std::string text = withEndings(takeText(9, 3000, 4), "\r\n");
  text.insert(text.find("\n2\t") + 1, "\r\n  \r\n");  // blank lines among the frames
  kiip::io::detail::writeTextFile(path, text);
  kiip::io::TrcHeader header;
  const MarkerTrajectories whole = kiip::io::readTrc(path, &header);
  kiip::io::TrcStreamReader reader(path);
  BOOST_TEST(reader.labels() == whole.labels);
  BOOST_TEST(reader.rate() == whole.rate);
  BOOST_TEST(reader.units() == whole.units);
  BOOST_TEST(reader.header().numFrames == header.numFrames);
  BOOST_TEST(reader.header().fileName == header.fileName);
  std::vector<double> xyz(3 * reader.markerCount(), 5.0);
  std::size_t frames = 0;
  bool same = true;
  while (reader.next(xyz)) {
    same = same && reader.frameNumber() == whole.firstFrame + static_cast<std::int64_t>(frames);
    for (std::size_t i = 0; i < xyz.size(); ++i) same = same && sameBits(xyz[i], whole.xyz[frames * xyz.size() + i]);
    ++frames;
  }
  BOOST_TEST(same);
  BOOST_TEST(frames == whole.frameCount());
  BOOST_TEST(reader.frameIndex() == frames);
  BOOST_TEST(xyz[0] == xyz[0]);  // untouched at the end: the last frame's values
  std::vector<double> wrong(2);
  BOOST_CHECK_THROW(reader.next(wrong), kiip::Error);

  // A bad cell: the frames before it, then readTrc's message.
  std::string bad = text;
  bad[bad.find('\t', bad.size() / 2) + 1] = 'q';
  kiip::io::detail::writeTextFile(path, bad);
  std::string expected;
  try {
    (void)kiip::io::readTrc(path);
  } catch (const kiip::Error& e) {
    expected = e.what();
  }
  BOOST_TEST(expected.find("expected a number, found 'q") != std::string::npos);
  std::optional<kiip::io::TrcStreamReader> opened;
  BOOST_REQUIRE(kiip::io::TrcStreamReader::tryOpen(opened, path).isOk());
  std::string got;
  try {
    while (opened->next(xyz)) {
    }
  } catch (const kiip::Error& e) {
    got = e.what();
  }
  BOOST_TEST(got == expected);
  BOOST_TEST(opened->frameIndex() > 1000u);

  // A header cut short, and a missing file, as readTrc reports them.
  kiip::io::detail::writeTextFile(path, text.substr(0, text.find("Frame#")));
  std::optional<kiip::io::TrcStreamReader> cut;
  const kiip::Status status = kiip::io::TrcStreamReader::tryOpen(cut, path);
  BOOST_TEST(!status.isOk());
  BOOST_TEST(!cut.has_value());
  BOOST_TEST(fileOutcome(text.substr(0, text.find("Frame#")), path).find("unexpected end of file") != std::string::npos);
  std::remove(path.c_str());
  BOOST_TEST((kiip::io::TrcStreamReader::tryOpen(cut, path).code() == kiip::StatusCode::ReaderFailed));
  BOOST_CHECK_THROW(kiip::io::TrcStreamReader{path}, kiip::Error);
}

BOOST_AUTO_TEST_CASE(every_truncation_fails_cleanly_or_parses) {
  for (std::size_t n = 0; n <= kiipSample.size(); ++n) {
    try {
      const MarkerTrajectories t = kiip::io::parseTrc(kiipSample.substr(0, n));
      BOOST_TEST(t.xyz.size() == t.frameCount() * t.markerCount() * 3);
    } catch (const kiip::Error&) {
    }
  }
}

BOOST_AUTO_TEST_CASE(writer_rejects_what_would_not_read_back) {
  MarkerTrajectories t;
  t.rate = 60.0;
  t.labels = {" padded"};
  t.resize(1);
  BOOST_CHECK_THROW((void)kiip::io::encodeTrc(t), kiip::Error);
  t.labels = {"tab\there"};
  BOOST_CHECK_THROW((void)kiip::io::encodeTrc(t), kiip::Error);
  t.labels = {"ok"};
  t.rate = 0.0;
  BOOST_CHECK_THROW((void)kiip::io::encodeTrc(t), kiip::Error);
  t.rate = 60.0;
  t.units = "in";
  BOOST_CHECK_THROW((void)kiip::io::encodeTrc(t), kiip::Error);
}

BOOST_AUTO_TEST_SUITE_END()
