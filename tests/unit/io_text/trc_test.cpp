// SPDX-License-Identifier: MIT
// TRC reader and writer: the header, both marker-name layouts, missing samples, units,
// exact round trips, and errors that name the line.
#include <boost/test/unit_test.hpp>

#include <kiip/io/trc.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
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
