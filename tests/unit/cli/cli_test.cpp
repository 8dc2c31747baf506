// SPDX-License-Identifier: MIT
// Runs the built `kiip` executable: synth -> solve round trips against the synthetic
// truth (C3D and TRC), exit codes for bad usage (2) and failed runs (1), bit-identical
// joints from a saved calibration, and the written BVH read back by Kiip's BVH reader;
// retargeting (--character, --roles, --no-foot-planting) onto synthetic characters written
// by the test, against the synthetic truth, and `kiip info CHAR.bvh`.
// The path of the executable comes from examples/kiip/CMakeLists.txt (KIIP_CLI_PATH).
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 warns falsely (-Wrestrict, PR 105329) on this file's own short string assignments
// (writeCharacter's joint names) once everything is inlined.
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
#include <kiip/io/bvh.hpp>
#include <kiip/io/trc.hpp>
#include <kiip/retarget/character_bvh_writer.hpp>
#include <kiip/retarget/character_pose.hpp>
#include <kiip/synth/body.hpp>
#include <kiip/synth/character.hpp>
#include <kiip/topology/presets.hpp>
#include <kiip/topology/traits.hpp>

#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#ifdef KIIP_CLI_PATH

#include <kiip_cli.hpp>

namespace {

namespace fs = std::filesystem;
using T = kiip::TopologyTraits<kiip::FullBody>;
constexpr double missing = std::numeric_limits<double>::quiet_NaN();

kiip::test::KiipCli& cli() {
  static kiip::test::KiipCli c("cli");
  return c;
}
const fs::path& work() { return cli().folder(); }
std::string at(const std::string& name) { return cli().at(name); }
using kiip::test::slurp;
using kiip::test::splitCsvLine;
using Run = kiip::test::CliRun;
Run runKiip(const std::string& args) { return cli().run(args); }

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::size_t lineCount(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

/// A joints CSV: the header cells and one row of numbers per line (NaN for empty cells).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Csv readCsv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  BOOST_TEST_REQUIRE(static_cast<bool>(in), "cannot read " << path);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = splitCsvLine(line);
    if (first) {
      csv.header = cells;
      first = false;
      continue;
    }
    std::vector<double> row;
    for (const std::string& cell : cells) {
      if (cell.empty()) {
        row.push_back(missing);
        continue;
      }
      double v = 0.0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      BOOST_TEST_REQUIRE((ec == std::errc() && end == cell.data() + cell.size()),
                         "bad cell '" << cell << "' in " << path);
      row.push_back(v);
    }
    csv.rows.push_back(row);
  }
  return csv;
}

std::vector<std::string> expectedHeader() {
  std::vector<std::string> h{"frame", "time"};
  for (std::size_t j = 0; j < T::jointCount; ++j)
    for (const char* axis : {".x", ".y", ".z"}) h.push_back(std::string(T::jointName(j)) + axis);
  return h;
}

struct Comparison {
  double max = 0.0, sum = 0.0;
  long compared = 0, empty = 0;
  [[nodiscard]] double mean() const { return compared > 0 ? sum / static_cast<double>(compared) : 0.0; }
};

/// Joint-by-joint distance between a solved joints CSV and the truth CSV (same layout).
Comparison compare(const Csv& solved, const Csv& truth) {
  BOOST_TEST_REQUIRE(solved.rows.size() == truth.rows.size());
  Comparison c;
  for (std::size_t r = 0; r < solved.rows.size(); ++r) {
    const auto& a = solved.rows[r];
    const auto& b = truth.rows[r];
    BOOST_TEST_REQUIRE(a.size() == 2 + 3 * T::jointCount);
    BOOST_TEST_REQUIRE(a[0] == static_cast<double>(r));
    BOOST_TEST_REQUIRE(a[1] == b[1]);
    for (std::size_t j = 0; j < T::jointCount; ++j) {
      const std::size_t i = 2 + 3 * j;
      if (std::isnan(a[i])) {
        ++c.empty;
        continue;
      }
      const double d = std::hypot(a[i] - b[i], a[i + 1] - b[i + 1], a[i + 2] - b[i + 2]);
      c.max = std::max(c.max, d);
      c.sum += d;
      ++c.compared;
    }
  }
  return c;
}

/// "clean.c3d" -> "clean_c3d": each take's own prefix for the files made from it.
std::string stemOf(const std::string& file) {
  std::string stem = file;
  stem[stem.rfind('.')] = '_';
  return stem;
}

/// A synthetic take written once per name: NAME.ext, STEM.markers, STEM.truth.csv.
void synth(const std::string& file, const std::string& options) {
  static std::map<std::string, bool> done;
  if (done[file]) return;
  const std::string stem = stemOf(file);
  const Run r = runKiip("synth " + file + " --markerset " + stem + ".markers --truth " + stem +
                     ".truth.csv --gym 8 --performance 3 " + options);
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  done[file] = true;
}

/// Solves NAME.ext with its marker set into STEM<tag>.csv (and more with `extra`).
Run solve(const std::string& file, const std::string& tag, const std::string& extra = "") {
  const std::string stem = stemOf(file);
  return runKiip("solve " + file + " --markerset " + stem + ".markers --joints " + stem + tag +
              ".csv " + extra);
}

void expectUsageError(const std::string& args, const std::string& reason) {
  BOOST_TEST_CONTEXT("kiip " << args) {
    const Run r = runKiip(args);
    BOOST_TEST(r.code == 2);
    BOOST_TEST(r.out.empty());
    BOOST_TEST(lineCount(r.err) == 2U, r.err);  // the reason, then the hint
    BOOST_TEST(contains(r.err, reason), r.err);
    BOOST_TEST(contains(r.err, "--help"), r.err);
  }
}

void expectFailedRun(const std::string& args, const std::string& reason) {
  BOOST_TEST_CONTEXT("kiip " << args) {
    const Run r = runKiip(args);
    BOOST_TEST(r.code == 1);
    BOOST_TEST(lineCount(r.err) == 1U, r.err);  // one line
    BOOST_TEST(contains(r.err, reason), r.err);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_command_has_help) {
  const Run top = runKiip("--help");
  BOOST_TEST(top.code == 0);
  for (const char* command : {"info", "synth", "solve", "demo"}) BOOST_TEST(contains(top.out, command));
  for (const char* command : {"info", "synth", "solve"}) {
    const Run r = runKiip(std::string(command) + " --help");
    BOOST_TEST(r.code == 0);
    BOOST_TEST(contains(r.out, std::string("usage: kiip ") + command), r.out);
    BOOST_TEST(r.err.empty());
    BOOST_TEST(runKiip(std::string(command) + " -h").out == r.out);
  }
  BOOST_TEST(contains(runKiip("solve --help").out, "FullBody"));
}

BOOST_AUTO_TEST_CASE(bad_usage_exits_2_with_a_reason_and_a_hint) {
  BOOST_TEST(runKiip("").code == 2);
  BOOST_TEST(runKiip("frobnicate").code == 2);
  expectUsageError("info", "no FILE given");
  expectUsageError("info a.c3d b.c3d", "one FILE only");
  expectUsageError("info a.c3d --up x", "--up: expected y or z");
  expectUsageError("info a.txt", "must be a .c3d or .trc file");
  expectUsageError("synth", "no output file");
  expectUsageError("synth out.bvh", "must be a .c3d or .trc file");
  expectUsageError("synth out.c3d --noise -1", "--noise");
  expectUsageError("synth out.c3d --noise 1mm", "expected a number, found '1mm'");
  expectUsageError("synth out.c3d --seed x", "--seed");
  expectUsageError("synth out.c3d --dropout 1", "--dropout");
  expectUsageError("synth out.c3d --bogus 3", "unknown option '--bogus'");
  expectUsageError("synth out.c3d --gym", "--gym needs a value");
  expectUsageError("synth out.c3d --rate 100 --rate 120", "given twice");
  expectUsageError("synth out.c3d --realism hard", "--realism: 'hard' is not one of none, harder");
  expectUsageError("solve", "no INPUT");
  expectUsageError("solve x.c3d --gym 0:8", "--markerset FILE is required");
  expectUsageError("solve x.c3d --markerset m", "either --gym START:END or --load-calibration");
  expectUsageError("solve x.c3d --markerset m --gym 0:8 --load-calibration c.kcal", "exclude each other");
  expectUsageError("solve x.c3d --markerset m --gym 8", "expected START:END");
  expectUsageError("solve x.c3d --markerset m --gym 5:2", "END must be after START");
  expectUsageError("solve x.c3d --markerset m --gym a:2", "expected a number, found 'a'");
  expectUsageError("solve x.c3d --markerset m --gym -1:2", "START must not be negative");
  expectUsageError("solve x.c3d --markerset m --load-calibration c --base-pose 1", "--base-pose needs --gym");
  expectUsageError("solve x.c3d --markerset m --gym 0:8 --rotation qr", "expected svd or triangle");
  expectUsageError("solve x.c3d --markerset m --gym 0:8 --filter kalman", "--filter: expected none or causal, found 'kalman'");
  expectUsageError("live x.c3d --markerset m --filter smooth", "--filter: expected none or causal, found 'smooth'");
  expectUsageError("solve x.csv --markerset m --gym 0:8", "must be a .c3d or .trc file");
}

BOOST_AUTO_TEST_CASE(failed_runs_exit_1_with_a_one_line_reason) {
  synth("fail.c3d", "");
  expectFailedRun("info missing.c3d", "missing.c3d");
  expectFailedRun("info missing.trc", "missing.trc");
  {
    std::ofstream garbage(at("garbage.c3d"), std::ios::binary);
    for (int i = 0; i < 2000; ++i) garbage.put(static_cast<char>((i * 131 + 7) & 0xff));
    std::ofstream text(at("garbage.trc"));
    text << "PathFileType\t4\n1\t2\t3\nnot a trc\n";
  }
  expectFailedRun("info garbage.c3d", "garbage.c3d");
  expectFailedRun("info garbage.trc", "garbage.trc");
  expectFailedRun("solve garbage.c3d --markerset fail_c3d.markers --gym 0:8", "garbage.c3d");
  expectFailedRun("solve fail.c3d --markerset nothing.markers --gym 0:8", "nothing.markers");
  {
    std::ofstream bad(at("bad.markers"));
    bad << "# a marker set with a typo\nlower_torso: lower_torso_1 lower_torso_2 lower_torso_3 "
           "lower_torso_4\nuper_torso: a b c d\n";
  }
  expectFailedRun("solve fail.c3d --markerset bad.markers --gym 0:8", "bad.markers:3: unknown limb 'uper_torso'");
  {
    std::ofstream bad(at("bad.kcal"));
    bad << "kiip-calibration 1\ntopology FullBody\nscalar double\nlimbs 1 x\n";
  }
  expectFailedRun("solve fail.c3d --markerset fail_c3d.markers --load-calibration bad.kcal", "bad.kcal:4:");
  expectFailedRun("solve fail.c3d --markerset fail_c3d.markers --load-calibration none.kcal", "none.kcal");
  expectFailedRun("solve fail.c3d --markerset fail_c3d.markers --gym 20:30", "after the last frame");
  expectFailedRun("solve fail.c3d --markerset fail_c3d.markers --gym 0:8 --joints /nonexistent/dir/j.csv",
                  "/nonexistent/dir/j.csv");
  // A take whose markers are missing some of the set's labels.
  {
    std::string set = slurp(at("fail_c3d.markers"));
    set.replace(set.find("head_1"), 6, "HEAD1");
    std::ofstream(at("renamed.markers")) << set;
  }
  expectFailedRun("solve fail.c3d --markerset renamed.markers --gym 0:8", "'HEAD1' (head)");
}

BOOST_AUTO_TEST_CASE(info_describes_rate_frames_units_axes_and_gaps) {
  synth("gaps.trc", "--dropout 0.02 --seed 5");
  const Run r = runKiip("info gaps.trc");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(contains(r.out, "format: TRC"));
  BOOST_TEST(contains(r.out, "rate: 120 Hz"));
  BOOST_TEST(contains(r.out, "frames: 1320 "));
  BOOST_TEST(contains(r.out, "units: mm"));
  BOOST_TEST(contains(r.out, "axes: y-up"));
  BOOST_TEST(contains(r.out, "markers: 62"));
  // The missing and gap counts of each marker, against an independent count.
  const kiip::io::MarkerTrajectories t = kiip::io::readTrc(at("gaps.trc"));
  long total_missing = 0;
  for (std::size_t m = 0; m < t.markerCount(); ++m) {
    long miss = 0, gaps = 0;
    bool in_gap = false;
    for (std::size_t f = 0; f < t.frameCount(); ++f) {
      const bool gone = !t.valid(f, m);
      miss += gone ? 1 : 0;
      gaps += gone && !in_gap ? 1 : 0;
      in_gap = gone;
    }
    total_missing += miss;
    std::istringstream lines(r.out);
    std::string line;
    bool found = false;
    while (std::getline(lines, line)) {
      std::istringstream cells(line);
      std::size_t index = 0;
      std::string label;
      long shown_missing = -1, shown_gaps = -1;
      if (!(cells >> index >> label >> shown_missing >> shown_gaps) || label != t.labels[m]) continue;
      found = true;
      BOOST_TEST(index == m + 1);
      BOOST_TEST(shown_missing == miss, t.labels[m]);
      BOOST_TEST(shown_gaps == gaps, t.labels[m]);
    }
    BOOST_TEST(found, t.labels[m]);
  }
  BOOST_TEST(total_missing > 1000);  // 2 % of 62 x 1320 samples

  synth("axes.c3d", "");
  const Run c = runKiip("info axes.c3d");
  BOOST_TEST(c.code == 0);
  BOOST_TEST(contains(c.out, "format: C3D (Intel processor, float points"));
  BOOST_TEST(contains(c.out, "axes: z-up"));
  BOOST_TEST(contains(runKiip("info axes.c3d --up y").out, "axes: y-up (--up y)"));
}

BOOST_AUTO_TEST_CASE(synth_then_solve_reproduces_the_truth_noise_free) {
  for (const std::string file : {"clean.c3d", "clean.trc"}) {
    BOOST_TEST_CONTEXT(file) {
      synth(file, "");
      const Run r = solve(file, "", "--gym 0:8");
      BOOST_TEST_REQUIRE(r.code == 0, r.err);
      BOOST_TEST(r.err.empty(), r.err);  // no progress bar: stdout is not a terminal
      BOOST_TEST(contains(r.out, "calibration: 960 gym frames"));
      BOOST_TEST(contains(r.out, "frames solved: 1320 of 1320"));
      BOOST_TEST(contains(r.out, "joint coverage: 100.00%"));
      BOOST_TEST(contains(r.out, "calibration time:"));
      BOOST_TEST(contains(r.out, "us per frame"));
      const std::string stem = stemOf(file);
      const Csv solved = readCsv(at(stem + ".csv"));
      const Csv truth = readCsv(at(stem + ".truth.csv"));
      BOOST_TEST((solved.header == expectedHeader()));
      BOOST_TEST((truth.header == expectedHeader()));
      BOOST_TEST_REQUIRE(solved.rows.size() == 1320U);
      BOOST_TEST(solved.rows[120][1] == 1.0);  // time in seconds
      const Comparison c = compare(solved, truth);
      BOOST_TEST_MESSAGE(file << " noise-free: max " << c.max << " mm, mean " << c.mean() << " mm");
      BOOST_TEST(c.empty == 0);
      BOOST_TEST(c.max < 0.01);
    }
  }
}

// Issue 12's harder actor through the command line: the four labels it never shows are
// dropped with a warning each, the limbs solve on 3 markers, and every joint is calculated.
// Its accuracy is docs/accuracy.md's business (kiip_accuracy --harder), not asserted here.
BOOST_AUTO_TEST_CASE(the_harder_actor_drops_its_never_shown_labels_and_solves_on_58_markers) {
  synth("harder.c3d", "--realism harder --noise 1");
  const Run r = solve("harder.c3d", "", "--gym 0:8");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  for (const std::string label : {"lower_arm_l_2", "lower_arm_r_2", "lower_leg_l_2", "lower_leg_r_2"})
    BOOST_TEST(contains(r.out, "'" + label + "' (lower_"), r.out);
  BOOST_TEST(contains(r.out, "missing in every frame; its limb keeps 3 of 4 markers; dropped from it"));
  BOOST_TEST(contains(r.out, "58 markers"), r.out);
  BOOST_TEST(contains(r.out, "joint coverage: 100.00%"), r.out);
  const Comparison c = compare(readCsv(at("harder_c3d.csv")), readCsv(at("harder_c3d.truth.csv")));
  BOOST_TEST_MESSAGE("harder actor, 1 mm noise, 8 s gym: mean " << c.mean() << " mm, max " << c.max
                                                                << " mm over the whole take");
  BOOST_TEST(c.empty == 0);
  BOOST_TEST(std::isfinite(c.mean()));
}

BOOST_AUTO_TEST_CASE(one_millimetre_of_noise_gives_under_two_millimetres_mean) {
  for (const std::string file : {"noisy.c3d", "noisy.trc"}) {
    BOOST_TEST_CONTEXT(file) {
      synth(file, "--noise 1 --seed 2");
      const Run r = solve(file, "", "--gym 0:8");
      BOOST_TEST_REQUIRE(r.code == 0, r.err);
      const std::string stem = stemOf(file);
      const Comparison c = compare(readCsv(at(stem + ".csv")), readCsv(at(stem + ".truth.csv")));
      BOOST_TEST_MESSAGE(file << " 1 mm noise: mean " << c.mean() << " mm, max " << c.max << " mm");
      BOOST_TEST(c.compared > 20000);
      BOOST_TEST(c.mean() < 2.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(the_triangle_rotation_and_occlusions_work_too) {
  synth("clean.c3d", "");
  const Run r = solve("clean.c3d", "_triangle", "--gym 0:8 --rotation triangle");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(contains(r.out, "rotation triangle"));
  const Comparison c = compare(readCsv(at("clean_c3d_triangle.csv")), readCsv(at("clean_c3d.truth.csv")));
  BOOST_TEST_MESSAGE("triangle, noise-free: max " << c.max << " mm");
  BOOST_TEST(c.max < 0.01);

  // Whole-limb occlusions and 20 % dropout: the joints that cannot be calculated are empty
  // cells, and every other one is still exact.
  synth("occluded.trc", "--occlusions 3 --dropout 0.2 --seed 8");
  const Run o = solve("occluded.trc", "", "--gym 0:8");
  BOOST_TEST_REQUIRE(o.code == 0, o.err);
  const Comparison e = compare(readCsv(at("occluded_trc.csv")), readCsv(at("occluded_trc.truth.csv")));
  BOOST_TEST_MESSAGE("3 occlusions: " << e.empty << " empty joint cells, max " << e.max << " mm");
  BOOST_TEST(e.max < 0.01);
  BOOST_TEST(e.empty > 0);
  BOOST_TEST(!contains(o.out, "joint coverage: 100.00%"));
  BOOST_TEST(e.compared + e.empty == 1320 * 16);
}

BOOST_AUTO_TEST_CASE(the_causal_filter_lowers_the_error_and_leaves_the_same_cells_empty) {
  for (const std::string file : {"noisy.trc", "occluded.trc"}) {
    BOOST_TEST_CONTEXT(file) {
      synth("noisy.trc", "--noise 1 --seed 2");
      synth("occluded.trc", "--occlusions 3 --dropout 0.2 --seed 8");
      const std::string stem = stemOf(file);
      const Run raw = solve(file, "_raw", "--gym 0:8");
      const Run none = solve(file, "_none", "--gym 0:8 --filter none");
      const Run causal = solve(file, "_causal", "--gym 0:8 --filter causal");
      BOOST_TEST_REQUIRE(raw.code == 0, raw.err);
      BOOST_TEST_REQUIRE(none.code == 0, none.err);
      BOOST_TEST_REQUIRE(causal.code == 0, causal.err);
      BOOST_TEST(!contains(raw.out, "filter:"));  // the raw solve's report is unchanged
      BOOST_TEST(contains(causal.out, "  filter: causal, constant-acceleration Kalman on the root point and on each joint relative to it"));
      BOOST_TEST(contains(causal.out, "us per frame\n"));
      BOOST_TEST(slurp(at(stem + "_none.csv")) == slurp(at(stem + "_raw.csv")));  // none is the default
      const Csv truth = readCsv(at(stem + ".truth.csv"));
      const Comparison r = compare(readCsv(at(stem + "_raw.csv")), truth);
      const Comparison c = compare(readCsv(at(stem + "_causal.csv")), truth);
      BOOST_TEST_MESSAGE(file << " (8 s gym + 3 s walk at 120 Hz): raw mean " << r.mean() << " mm, max "
                              << r.max << "; --filter causal mean " << c.mean() << " mm, max " << c.max
                              << "; empty cells " << r.empty << " / " << c.empty);
      BOOST_TEST(c.empty == r.empty);  // nothing filled in, nothing dropped
      BOOST_TEST(c.compared == r.compared);
      if (file == "noisy.trc") BOOST_TEST(c.mean() < 0.9 * r.mean());
      else BOOST_TEST(c.max < 5.0);  // noise-free: only the filter's lag, as in kiip_test_filter
    }
  }
}

namespace {

/// `kiip solve` with `option` beside the plain solve, on a noisy take and on one with dropout
/// and occlusions: its summary names it, the same joint-frames are calculated, and the mean
/// joint error is below `factor` times the plain solve's.
void checkLowersTheErrorWithTheSameCells(const std::string& option, const std::string& named,
                                         double factor) {
  for (const std::string file : {"noisy.trc", "occluded_noisy.trc"}) {
    BOOST_TEST_CONTEXT(file << ", " << option) {
      synth("noisy.trc", "--noise 1 --seed 2");
      synth("occluded_noisy.trc", "--occlusions 3 --dropout 0.2 --seed 8 --noise 1");
      const std::string stem = stemOf(file);
      const Run raw = solve(file, "_plain", "--gym 0:8");
      const Run with = solve(file, "_with_option", "--gym 0:8 " + option);
      BOOST_TEST_REQUIRE(raw.code == 0, raw.err);
      BOOST_TEST_REQUIRE(with.code == 0, with.err);
      BOOST_TEST(!contains(raw.out, named));
      BOOST_TEST(contains(with.out, "us per frame (" + named + ")\n"));
      const Csv truth = readCsv(at(stem + ".truth.csv"));
      const Comparison r = compare(readCsv(at(stem + "_plain.csv")), truth);
      const Comparison w = compare(readCsv(at(stem + "_with_option.csv")), truth);
      BOOST_TEST_MESSAGE(file << " (8 s gym + 3 s walk at 120 Hz): mean " << r.mean() << " mm, max "
                              << r.max << "; " << option << " mean " << w.mean() << " mm, max " << w.max);
      BOOST_TEST(w.empty == r.empty);
      BOOST_TEST(w.compared == r.compared);
      BOOST_TEST(w.mean() < factor * r.mean());
    }
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_refinement_lowers_the_error_and_leaves_the_same_cells_empty) {
  // --refine (SolveOptions::refineSkeleton): every frame's limb poses refined together.
  checkLowersTheErrorWithTheSameCells("--refine", "joint-constrained refinement on", 0.9);
}

BOOST_AUTO_TEST_CASE(covariance_weights_lower_the_error_and_leave_the_same_cells_empty) {
  // --covariance-weights (SolveOptions::covarianceWeights): each joint from its two limbs'
  // estimates weighted by their 3 x 3 error models; the gates, hence the cells calculated, are
  // the plain solve's.
  checkLowersTheErrorWithTheSameCells("--covariance-weights", "covariance-weighted joints", 0.97);
}

BOOST_AUTO_TEST_CASE(occlusion_prediction_fills_empty_cells_and_names_them) {
  // --predict-occluded (SolveOptions::predictOccludedSeconds): the joints CSV gains a last
  // column, "predicted", naming the joints of the row that are predictions; their cells are
  // filled, every other cell is byte for byte the plain solve's.
  synth("occluded_noisy.trc", "--occlusions 3 --dropout 0.2 --seed 8 --noise 1");
  const std::string stem = stemOf("occluded_noisy.trc");
  const Run plain = solve("occluded_noisy.trc", "_plain", "--gym 0:8");
  const Run predicted = solve("occluded_noisy.trc", "_predicted", "--gym 0:8 --predict-occluded 0.5");
  BOOST_TEST_REQUIRE(plain.code == 0, plain.err);
  BOOST_TEST_REQUIRE(predicted.code == 0, predicted.err);
  BOOST_TEST(!contains(plain.out, "occlusion prediction"));
  BOOST_TEST(contains(predicted.out, "  occlusion prediction: up to 0.5 s; "), predicted.out);
  auto rows = [](const std::string& path) {
    std::vector<std::vector<std::string>> out;
    std::istringstream in(slurp(path));
    std::string line;
    while (std::getline(in, line)) out.push_back(splitCsvLine(line));
    return out;
  };
  const auto a = rows(at(stem + "_plain.csv"));
  const auto b = rows(at(stem + "_predicted.csv"));
  const Csv truth = readCsv(at(stem + ".truth.csv"));
  std::vector<std::string> header = expectedHeader();
  BOOST_TEST_REQUIRE((a.at(0) == header));
  header.push_back("predicted");
  BOOST_TEST_REQUIRE((b.at(0) == header));
  BOOST_TEST_REQUIRE(a.size() == b.size());
  long filled = 0, mismatched = 0;
  double sum = 0.0, max = 0.0;
  for (std::size_t r = 1; r < a.size(); ++r) {
    BOOST_TEST_REQUIRE(b[r].size() == a[r].size() + 1);
    const std::string& names = b[r].back();
    for (std::size_t j = 0; j < T::jointCount; ++j) {
      const std::size_t i = 2 + 3 * j;
      const std::string name(T::jointName(j));
      const bool named = (" " + names + " ").find(" " + name + " ") != std::string::npos;
      if (!named) {
        mismatched += std::equal(a[r].begin() + static_cast<long>(i), a[r].begin() + static_cast<long>(i) + 3,
                                 b[r].begin() + static_cast<long>(i)) ? 0 : 1;
        continue;
      }
      // A prediction only where the plain solve had nothing.
      mismatched += a[r][i].empty() && !b[r][i].empty() ? 0 : 1;
      double p[3];
      for (std::size_t c = 0; c < 3; ++c) p[c] = std::stod(b[r][i + c]);
      const auto& t = truth.rows[r - 1];
      const double d = std::hypot(p[0] - t[i], p[1] - t[i + 1], p[2] - t[i + 2]);
      sum += d;
      max = std::max(max, d);
      ++filled;
    }
  }
  BOOST_TEST_MESSAGE("--predict-occluded 0.5 (8 s gym + 3 s walk, 1 mm noise, 20 % dropout, 3 occlusions): "
                     << filled << " cells predicted, mean " << (filled > 0 ? sum / static_cast<double>(filled) : 0.0)
                     << " mm, max " << max << " mm");
  BOOST_TEST(mismatched == 0);
  BOOST_TEST(filled > 0);
  BOOST_TEST(max < 60.0);  // measured 39.8 mm (6.2 mm mean, 199 cells)

  expectUsageError("solve occluded_noisy.trc --markerset occluded_noisy_trc.markers --gym 0:8 --predict-occluded 0",
                   "--predict-occluded: expected a positive number of seconds");
  expectUsageError("solve occluded_noisy.trc --markerset occluded_noisy_trc.markers --gym 0:8 --predict-occluded soon",
                   "--predict-occluded: expected a number");
}

BOOST_AUTO_TEST_CASE(the_base_pose_is_the_first_complete_frame_asked_for) {
  // A lead-in of 0.5 s hides one marker per frame: the base pose is frame 60.
  synth("leadin.trc", "--lead-in 0.5");
  const Run a = solve("leadin.trc", "_a", "--gym 0:8.5");
  BOOST_TEST_REQUIRE(a.code == 0, a.err);
  BOOST_TEST(contains(a.out, "base pose frame 60 (0.5 s)"), a.out);
  const Run b = solve("leadin.trc", "_b", "--gym 0.5:8.5 --base-pose 2");
  BOOST_TEST_REQUIRE(b.code == 0, b.err);
  BOOST_TEST(contains(b.out, "gym 0.5 s to 8.5 s (frames 60 to 1020)"), b.out);
  BOOST_TEST(contains(b.out, "base pose frame 240 (2 s)"), b.out);
  expectFailedRun("solve leadin.trc --markerset leadin_trc.markers --gym 0:0.4", "no base pose");
}

BOOST_AUTO_TEST_CASE(a_loaded_calibration_gives_bit_identical_joints) {
  synth("noisy.c3d", "--noise 1 --seed 2");
  const Run saved = solve("noisy.c3d", "_saved", "--gym 0:8 --save-calibration noisy.kcal");
  BOOST_TEST_REQUIRE(saved.code == 0, saved.err);
  const Run loaded = solve("noisy.c3d", "_loaded", "--load-calibration noisy.kcal --save-calibration again.kcal");
  BOOST_TEST_REQUIRE(loaded.code == 0, loaded.err);
  BOOST_TEST(contains(loaded.out, "calibration: loaded from noisy.kcal"));
  const std::string a = slurp(at("noisy_c3d_saved.csv")), b = slurp(at("noisy_c3d_loaded.csv"));
  BOOST_TEST(a.size() > 100000U);
  BOOST_TEST((a == b));
  // Re-saved, the calibration is the same apart from its comments.
  auto data = [](const std::string& text) {
    std::string out;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line))
      if (!line.empty() && line[0] != '#') out += line + '\n';
    return out;
  };
  BOOST_TEST((data(slurp(at("noisy.kcal"))) == data(slurp(at("again.kcal")))));
  // ... and a different calibration does change the joints (the comparison can fail).
  synth("other.c3d", "--noise 1 --seed 9");
  const Run other = solve("noisy.c3d", "_other", "--load-calibration other.kcal");
  BOOST_TEST(other.code == 1);  // not saved yet
  BOOST_TEST_REQUIRE(solve("other.c3d", "", "--gym 0:8 --save-calibration other.kcal").code == 0);
  BOOST_TEST_REQUIRE(solve("noisy.c3d", "_other", "--load-calibration other.kcal").code == 0);
  BOOST_TEST((slurp(at("noisy_c3d_other.csv")) != a));
}

BOOST_AUTO_TEST_CASE(a_batch_of_takes_gives_what_each_take_gives_alone) {
  // Three takes of one synthetic subject (a C3D, the same take as TRC, a shorter C3D with
  // other noise), one calibration from the first.
  synth("batch1.c3d", "--noise 1 --seed 4 --dropout 0.01");
  synth("batch2.trc", "--noise 1 --seed 4 --dropout 0.01");
  BOOST_TEST_REQUIRE(runKiip("synth batch3.c3d --seed 4 --gym 8 --performance 5 --noise 0.5").code == 0);
  const Run cal = runKiip("solve batch1.c3d --markerset batch1_c3d.markers --gym 0:8 "
                          "--save-calibration batch.kcal");
  BOOST_TEST_REQUIRE(cal.code == 0, cal.err);
  std::vector<std::string> alone;
  for (const char* take : {"batch1.c3d", "batch2.trc", "batch3.c3d"}) {
    const std::string stem = stemOf(take);
    const Run r = runKiip(std::string("solve ") + take +
                          " --markerset batch1_c3d.markers --load-calibration batch.kcal --joints " +
                          stem + "_alone.csv --bvh " + stem + "_alone.bvh");
    BOOST_TEST_REQUIRE(r.code == 0, r.err);
    alone.push_back(r.out);
  }
  const Run batch = runKiip("solve batch1.c3d batch2.trc batch3.c3d --markerset batch1_c3d.markers "
                            "--load-calibration batch.kcal --out-dir batch_out");
  BOOST_TEST_REQUIRE(batch.code == 0, batch.err);
  BOOST_TEST(batch.err.empty(), batch.err);  // no progress bars: stdout is not a terminal
  std::size_t from = 0;
  for (const std::string stem : {"batch1", "batch2", "batch3"}) {
    BOOST_TEST_CONTEXT(stem) {
      const std::string ext = stem == "batch2" ? "_trc" : "_c3d";
      const std::string csv = slurp(at("batch_out/" + stem + ".csv"));
      const std::string bvh = slurp(at("batch_out/" + stem + ".bvh"));
      BOOST_TEST(csv.size() > 100000U);
      BOOST_TEST(bvh.size() > 100000U);
      BOOST_TEST((csv == slurp(at(stem + ext + "_alone.csv"))));
      BOOST_TEST((bvh == slurp(at(stem + ext + "_alone.bvh"))));
      // Each take's report, whole and in the order given.
      const std::size_t input = batch.out.find("input: " + stem + ".", from);
      BOOST_TEST_REQUIRE(input != std::string::npos, batch.out);
      const std::size_t wrote = batch.out.find("wrote batch_out/" + stem + ".bvh", input);
      BOOST_TEST_REQUIRE(wrote != std::string::npos, batch.out);
      BOOST_TEST(batch.out.find("input: ", input + 1) > wrote);
      from = wrote;
    }
  }
  BOOST_TEST(contains(batch.out, "batch: 3 takes solved, 0 failed"), batch.out);
  // The report of a take in the batch is the one it prints alone, bar the outputs' paths and
  // the timings.
  auto steady = [](const std::string& text) {
    std::string out;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line))
      if (!contains(line, " time: ") && !contains(line, "wrote ")) out += line + '\n';
    return out;
  };
  const std::size_t second = batch.out.find("input: batch2.trc");
  BOOST_TEST((steady(batch.out.substr(0, second)) == steady(alone[0])));

  // A failing take fails alone: the others are written, the exit code is 1.
  const Run broken = runKiip("solve batch1.c3d missing.c3d --markerset batch1_c3d.markers "
                             "--load-calibration batch.kcal --out-dir batch_broken");
  BOOST_TEST(broken.code == 1);
  BOOST_TEST(contains(broken.err, "missing.c3d"), broken.err);
  BOOST_TEST(lineCount(broken.err) == 1U, broken.err);
  BOOST_TEST((slurp(at("batch_broken/batch1.csv")) == slurp(at("batch1_c3d_alone.csv"))));
  BOOST_TEST(contains(broken.out, "batch: 1 takes solved, 1 failed"), broken.out);

  expectUsageError("solve a.c3d b.c3d --markerset m --load-calibration c.kcal", "need --out-dir");
  expectUsageError("solve a.c3d b.c3d --markerset m --gym 0:8 --out-dir o", "--load-calibration");
  expectUsageError("solve a.c3d x/a.trc --markerset m --load-calibration c --out-dir o", "two takes are named 'a'");
  expectUsageError("solve a.c3d --markerset m --load-calibration c --out-dir o --joints j.csv", "drop --joints");
  expectUsageError("solve a.c3d b.c3d --markerset m --load-calibration c --out-dir o --save-calibration s",
                   "--save-calibration takes one INPUT");
}

BOOST_AUTO_TEST_CASE(the_bvh_read_back_matches_the_joints_csv) {
  struct Case {
    std::string file, options;
    double tolerance;
  };
  for (const Case& k : {Case{"clean.c3d", "", 0.1}, Case{"clean.trc", "", 0.1},
                        Case{"noisy.c3d", "--noise 1 --seed 2", 2.0}}) {
    BOOST_TEST_CONTEXT(k.file) {
      synth(k.file, k.options);
      const std::string stem = stemOf(k.file);
      const Run r = solve(k.file, "_bvh", "--gym 0:8 --bvh " + stem + ".bvh");
      BOOST_TEST_REQUIRE(r.code == 0, r.err);
      const kiip::io::BvhFile bvh = kiip::io::readBvh(at(stem + ".bvh"));
      const Csv csv = readCsv(at(stem + "_bvh.csv"));
      BOOST_TEST_REQUIRE(bvh.frames == csv.rows.size());
      BOOST_TEST(std::abs(bvh.frameTime - 1.0 / 120.0) < 1e-15);
      BOOST_TEST(bvh.joints[0].name == "lower_torso");
      std::vector<int> index(T::jointCount);
      for (std::size_t j = 0; j < T::jointCount; ++j) {
        index[j] = bvh.findJoint(T::jointName(j));
        BOOST_TEST_REQUIRE(index[j] >= 0, T::jointName(j));
      }
      const bool z_up = k.file.ends_with(".c3d");
      std::vector<Eigen::Isometry3d> world;
      double worst = 0.0;
      for (std::size_t f = 0; f < bvh.frames; ++f) {
        kiip::io::bvhWorldTransforms(bvh, f, world);
        for (std::size_t j = 0; j < T::jointCount; ++j) {
          const double* p = &csv.rows[f][2 + 3 * j];
          // The BVH is y-up; the CSV in the file's axes (z-up C3D: (x, y, z) -> (x, z, -y)).
          const kiip::Vec3d expected = z_up ? kiip::Vec3d(p[0], p[2], -p[1]) : kiip::Vec3d(p[0], p[1], p[2]);
          worst = std::max(worst, (world[static_cast<std::size_t>(index[j])].translation() - expected).norm());
        }
      }
      BOOST_TEST_MESSAGE(k.file << ": BVH vs joints CSV max " << worst << " mm");
      BOOST_TEST(worst < k.tolerance);
    }
  }
}

namespace {

/// A synthetic character (the actor's skeleton as `spec` changes it) written as a one-frame
/// BVH at rest; `rename` gives every joint a name no detection can read (j0, j1, ...).
kiip::retarget::Character writeCharacter(const std::string& name,
                                         const kiip::synth::CharacterSpec& spec,
                                         bool rename = false) {
  kiip::retarget::Character c =
      kiip::synth::makeCharacter(kiip::synth::Body::make(1.75), spec).character;
  if (rename)
    for (std::size_t j = 0; j < c.size(); ++j) c.joints[j].name = "j" + std::to_string(j);
  kiip::retarget::CharacterBvhWriter writer(c, 1.0 / 30.0);
  kiip::retarget::CharacterPose<double> rest(c.size());
  for (std::size_t j = 0; j < c.size(); ++j) {
    rest.localRotation[j] = c.joints[j].rotation;
    rest.localTranslation[j] = c.joints[j].offset;
  }
  writer.addFrame(rest);
  kiip::io::writeBvh(at(name), writer.file());
  return c;
}

/// The number after `label` in the output, or NaN.
double numberAfter(const std::string& text, const std::string& label) {
  const std::size_t at_label = text.find(label);
  if (at_label == std::string::npos) return missing;
  std::istringstream in(text.substr(at_label + label.size()));
  double v = missing;
  in >> v;
  return v;
}

/// The largest angle (degrees) over every frame between a bone of the retargeted character
/// (BVH joint positions) and the same bone of the actor's truth (clean.trc: y-up, so the
/// truth's axes are the BVH's). Bones: joint names as makeCharacter gives them (with
/// `renamed`, joint k is called j<k>: k is the joint's index in `names`) and the FullBody
/// joints they stand on.
double worstBoneDeg(const kiip::io::BvhFile& bvh, const Csv& truth, bool arms, bool legs,
                    const std::vector<std::string>& names, bool renamed = false) {
  struct Bone {
    std::string from, to, actorFrom, actorTo;
  };
  std::vector<Bone> bones;
  for (const std::string side : {"_l", "_r"}) {
    if (arms) {
      bones.push_back({"clavicle" + side, "shoulder" + side, "sternoclavicular" + side, "shoulder" + side});
      bones.push_back({"shoulder" + side, "elbow" + side, "shoulder" + side, "elbow" + side});
      bones.push_back({"elbow" + side, "wrist" + side, "elbow" + side, "wrist" + side});
    }
    if (legs) {
      bones.push_back({"hip" + side, "knee" + side, "hip" + side, "knee" + side});
      bones.push_back({"knee" + side, "ankle" + side, "knee" + side, "ankle" + side});
    }
  }
  auto bvhIndex = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    BOOST_TEST_REQUIRE((it != names.end()), name);
    // The writer lists joints depth first: find them by name, not by index.
    const int j = bvh.findJoint(renamed ? "j" + std::to_string(it - names.begin()) : name);
    BOOST_TEST_REQUIRE(j >= 0, name);
    return static_cast<std::size_t>(j);
  };
  auto truthColumn = [&](const std::string& joint) {
    const auto it = std::find(truth.header.begin(), truth.header.end(), joint + ".x");
    BOOST_TEST_REQUIRE((it != truth.header.end()), joint);
    return static_cast<std::size_t>(it - truth.header.begin());
  };
  BOOST_TEST_REQUIRE(bvh.frames == truth.rows.size());
  std::vector<Eigen::Isometry3d> world;
  double worst = 0.0;
  for (std::size_t f = 0; f < bvh.frames; ++f) {
    kiip::io::bvhWorldTransforms(bvh, f, world);
    for (const Bone& b : bones) {
      const kiip::Vec3d mine =
          world[bvhIndex(b.to)].translation() - world[bvhIndex(b.from)].translation();
      const double* p = &truth.rows[f][truthColumn(b.actorFrom)];
      const double* q = &truth.rows[f][truthColumn(b.actorTo)];
      const kiip::Vec3d actor(q[0] - p[0], q[1] - p[1], q[2] - p[2]);
      worst = std::max(worst, std::atan2(mine.cross(actor).norm(), mine.dot(actor)) * 180.0 / 3.14159265358979323846);
    }
  }
  return worst;
}

std::vector<std::string> namesOf(const kiip::retarget::Character& c) {
  std::vector<std::string> out;
  for (const auto& j : c.joints) out.push_back(j.name);
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(solve_retargets_onto_a_character_of_other_proportions) {
  synth("clean.trc", "");
  // Centimetres, 0.8x the actor, long arms in an A-pose, a three-joint spine, roll joints and
  // fingers: nothing like the actor's own skeleton but the roles.
  const kiip::retarget::Character c = writeCharacter(
      "child.bvh", {.scale = 80.0, .armScale = 1.2, .aPoseDegrees = 35.0, .spineJoints = 3,
                    .neckJoints = 2, .upperArmRoll = true, .forearmRoll = true, .fingerJoints = 2});
  const Run r = solve("clean.trc", "_child", "--gym 0:8 --bvh child_out.bvh --character child.bvh");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(r.err.empty(), r.err);
  BOOST_TEST(contains(r.out, "character: 'child.bvh', " + std::to_string(c.size()) + " joints"), r.out);
  BOOST_TEST(contains(r.out, "roles: 25 of 25"), r.out);  // every role, detected from the names
  BOOST_TEST(contains(r.out, "spine: spine_1, spine_2, spine_3"), r.out);
  BOOST_TEST(contains(r.out, "foot planting: on"), r.out);
  BOOST_TEST(contains(r.out, "wrote child_out.bvh (character BVH"), r.out);
  // Legs of the actor's proportions, 0.8x, in centimetres: 80 character units per metre.
  const double scale = numberAfter(r.out, "root scale: ");
  BOOST_TEST_MESSAGE("child 0.8x in cm: root scale " << scale);
  BOOST_TEST(std::abs(scale - 80.0) < 0.4);
  // Planting keeps the feet on the floor (1 mm = 0.1 cm).
  BOOST_TEST(numberAfter(r.out, "max foot below floor (every frame): ") <= 0.1);

  const kiip::io::BvhFile bvh = kiip::io::readBvh(at("child_out.bvh"));
  BOOST_TEST_REQUIRE(bvh.joints.size() == c.size());
  for (std::size_t j = 0; j < c.size(); ++j) BOOST_TEST(bvh.findJoint(c.joints[j].name) >= 0, c.joints[j].name);
  BOOST_TEST(std::abs(bvh.frameTime - 1.0 / 120.0) < 1e-15);
  const Csv truth = readCsv(at("clean_trc.truth.csv"));
  // The arms follow the actor's (planting moves only the legs).
  const double arms = worstBoneDeg(bvh, truth, true, false, namesOf(c));
  BOOST_TEST_MESSAGE("child: worst arm bone direction " << arms << " deg");
  BOOST_TEST(arms < 1.0);
  // The hips stand at 0.8x the actor's pelvis height (here: frame 0, the T-pose).
  const double pelvis_y = 0.5 * (truth.rows[0][2 + 3 * 10 + 1] + truth.rows[0][2 + 3 * 13 + 1]);
  BOOST_TEST_REQUIRE(T::jointName(10) == "hip_l");
  BOOST_TEST_REQUIRE(T::jointName(13) == "hip_r");
  std::vector<Eigen::Isometry3d> world;
  kiip::io::bvhWorldTransforms(bvh, 0, world);
  const double hips_y = 0.5 * (world[static_cast<std::size_t>(bvh.findJoint("hip_l"))].translation().y() +
                               world[static_cast<std::size_t>(bvh.findJoint("hip_r"))].translation().y());
  BOOST_TEST(std::abs(hips_y - 0.08 * pelvis_y) < 0.2);  // mm -> cm, 0.8x; within 2 mm

  // Without foot planting the legs follow the actor's too, and the arms are unchanged.
  const Run off = solve("clean.trc", "_child_off",
                        "--gym 0:8 --bvh child_off.bvh --character child.bvh --no-foot-planting");
  BOOST_TEST_REQUIRE(off.code == 0, off.err);
  BOOST_TEST(contains(off.out, "foot planting: off; stances: 0, flat phases: 0"), off.out);
  const kiip::io::BvhFile free = kiip::io::readBvh(at("child_off.bvh"));
  const double all = worstBoneDeg(free, truth, true, true, namesOf(c));
  BOOST_TEST_MESSAGE("child, no foot planting: worst limb bone direction " << all << " deg");
  BOOST_TEST(all < 1.0);
  BOOST_TEST(std::abs(worstBoneDeg(free, truth, true, false, namesOf(c)) - arms) < 1e-6);
}

BOOST_AUTO_TEST_CASE(roles_come_from_a_mapping_file_when_the_names_mean_nothing) {
  synth("clean.trc", "");
  const kiip::retarget::Character named =
      writeCharacter("named.bvh", {.scale = 1.1, .legScale = 0.9, .aPoseDegrees = 20.0});
  const kiip::retarget::Character robot =
      writeCharacter("robot.bvh", {.scale = 1.1, .legScale = 0.9, .aPoseDegrees = 20.0}, true);
  // Names that mean nothing: no legs found, a one-line reason pointing to --roles.
  expectFailedRun("solve clean.trc --markerset clean_trc.markers --gym 0:8 --bvh r.bvh --character robot.bvh",
                  "no legs to retarget onto");
  expectFailedRun("solve clean.trc --markerset clean_trc.markers --gym 0:8 --bvh r.bvh --character robot.bvh",
                  "--roles FILE");
  // The mapping file, written by hand from the joints' true roles.
  {
    std::ofstream roles(at("robot.roles"));
    roles << "# robot.bvh: joint j<k> is the synthetic character's joint k\n";
    for (std::size_t j = 0; j < named.size(); ++j)
      if (named.joints[j].role != kiip::SkeletonRole::None)
        roles << kiip::roleName(named.joints[j].role) << ": j" << j << "\n";
  }
  const Run r = solve("clean.trc", "_robot",
                      "--gym 0:8 --bvh robot_out.bvh --character robot.bvh --roles robot.roles --no-foot-planting");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(contains(r.out, "shoulder_l: j"), r.out);
  const Csv truth = readCsv(at("clean_trc.truth.csv"));
  // Bones found through the original names, joint k = j<k>.
  const double worst =
      worstBoneDeg(kiip::io::readBvh(at("robot_out.bvh")), truth, true, true, namesOf(named), true);
  BOOST_TEST_MESSAGE("robot via --roles: worst limb bone direction " << worst << " deg");
  BOOST_TEST(worst < 1.0);
  // The same as the named character with detected roles, joint for joint.
  const Run n = solve("clean.trc", "_named",
                      "--gym 0:8 --bvh named_out.bvh --character named.bvh --no-foot-planting");
  BOOST_TEST_REQUIRE(n.code == 0, n.err);
  const kiip::io::BvhFile a = kiip::io::readBvh(at("robot_out.bvh"));
  const kiip::io::BvhFile b = kiip::io::readBvh(at("named_out.bvh"));
  BOOST_TEST_REQUIRE(a.values.size() == b.values.size());
  double differ = 0.0;
  for (std::size_t i = 0; i < a.values.size(); ++i) differ = std::max(differ, std::abs(a.values[i] - b.values[i]));
  BOOST_TEST(differ < 1e-9);
  (void)robot;

  // `kiip info` prints the roles as a mapping file that gives them back.
  const Run info = runKiip("info robot.bvh --roles robot.roles");
  BOOST_TEST_REQUIRE(info.code == 0, info.err);
  BOOST_TEST(contains(info.out, "format: BVH (" + std::to_string(named.size()) + " joints, 1 frames"), info.out);
  const std::size_t mapping = info.out.find("mapping file:\n");
  BOOST_TEST_REQUIRE(mapping != std::string::npos, info.out);
  std::ofstream(at("robot_again.roles")) << info.out.substr(mapping + 14);
  const Run again = solve("clean.trc", "_robot_again",
                          "--gym 0:8 --bvh robot_again.bvh --character robot.bvh --roles robot_again.roles --no-foot-planting");
  BOOST_TEST_REQUIRE(again.code == 0, again.err);
  BOOST_TEST((slurp(at("robot_again.bvh")) == slurp(at("robot_out.bvh"))));
  const Run detected = runKiip("info named.bvh");
  BOOST_TEST_REQUIRE(detected.code == 0, detected.err);
  // No spine or neck joints, no roll joints: 25 - 6 roles.
  BOOST_TEST(contains(detected.out, "roles: 19 of 25"), detected.out);
  BOOST_TEST(contains(detected.out, "\nknee_r: knee_r\n"), detected.out);
}

BOOST_AUTO_TEST_CASE(bad_characters_and_mapping_files_are_clear_errors) {
  synth("clean.trc", "");
  writeCharacter("good.bvh", {});
  const std::string solve_args = "solve clean.trc --markerset clean_trc.markers --gym 0:8 ";
  expectUsageError(solve_args + "--roles r.txt", "--roles needs --character");
  expectUsageError(solve_args + "--no-foot-planting", "--no-foot-planting needs --character");
  expectUsageError(solve_args + "--character good.bvh", "--character needs --bvh OUT.bvh");
  expectUsageError(solve_args + "--bvh o.bvh --character good.txt", "must be a .bvh file");
  expectUsageError(solve_args + "--bvh o.bvh --character good.bvh --no-foot-planting=1", "takes no value");
  expectUsageError("demo --roles r.txt", "--roles needs --character");
  expectUsageError("demo --character c.c3d", "must be a .bvh file");
  expectUsageError("info good.bvh --up z", "--up is for marker files");
  expectUsageError("info clean.trc --roles r.txt", "--roles is for a BVH file");
  expectFailedRun(solve_args + "--bvh o.bvh --character absent.bvh", "absent.bvh");
  expectFailedRun("info absent.bvh", "absent.bvh");
  expectFailedRun("demo --character absent.bvh", "absent.bvh");
  {
    std::ofstream(at("garbage.bvh")) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n";
  }
  expectFailedRun(solve_args + "--bvh o.bvh --character garbage.bvh", "garbage.bvh");
  // A BVH without legs: an upper body only.
  {
    std::ofstream(at("torso.bvh"))
        << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 100 0\n  CHANNELS 6 Xposition Yposition Zposition "
           "Zrotation Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 "
           "Zrotation Xrotation Yrotation\n    JOINT Head\n    {\n      OFFSET 0 30 0\n      CHANNELS 3 "
           "Zrotation Xrotation Yrotation\n      End Site\n      {\n        OFFSET 0 10 0\n      }\n    "
           "}\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 100 0 0 0 0 0 0 0 0 0 0\n";
  }
  expectFailedRun(solve_args + "--bvh o.bvh --character torso.bvh", "'torso.bvh': no legs to retarget onto");
  expectFailedRun(solve_args + "--bvh o.bvh --character torso.bvh", "hip_l, knee_l, ankle_l");
  // Bad mapping files: the file and line, one line.
  std::ofstream(at("typo.roles")) << "hips: hips\nshoulder_x: shoulder_l\n";
  expectFailedRun(solve_args + "--bvh o.bvh --character good.bvh --roles typo.roles", "typo.roles:2:");
  std::ofstream(at("nobone.roles")) << "hips: hips\nhip_l: thigh.L\n";
  expectFailedRun(solve_args + "--bvh o.bvh --character good.bvh --roles nobone.roles",
                  "nobone.roles:2: the character has no bone named 'thigh.L'");
  expectFailedRun(solve_args + "--bvh o.bvh --character good.bvh --roles absent.roles", "absent.roles");
  // A mapping without legs.
  std::ofstream(at("nolegs.roles")) << "hips: hips\nhead: head\n";
  expectFailedRun(solve_args + "--bvh o.bvh --character good.bvh --roles nolegs.roles",
                  "with 'nolegs.roles': no legs to retarget onto");
}

BOOST_AUTO_TEST_CASE(the_demo_retargets_onto_a_character_of_other_proportions) {
  std::filesystem::create_directories(work() / "demo");
  const Run d = runKiip("demo --gym 6 --performance 6 --noise 0 --dropout 0 --occlusions 0 --bvh demo/actor.bvh");
  BOOST_TEST_REQUIRE(d.code == 0, d.err);
  BOOST_TEST(contains(d.out, "BVH written to demo/kiip_demo_character.bvh"), d.out);
  BOOST_TEST(contains(d.out, "roles: 23 of 25"), d.out);  // no upper-arm roll joints
  BOOST_TEST(contains(d.out, "foot planting: on"), d.out);
  // The actor walks over planted feet: stances, feet on the floor in every frame, flat feet
  // still. The slide is the tool's honest figure: over every frame of each detected flat
  // phase and the 3 after it (6.7 mm worst, 2.5 mm mean on this walk of the generous actor;
  // the targets on a heel-strike walk are asserted in tests/unit/retarget_walk).
  const double stances = numberAfter(d.out, "stances: ");
  const double worst = numberAfter(d.out, "(and 3 frames after): worst ");
  const double mean = numberAfter(d.out, " mm, mean ");
  BOOST_TEST_MESSAGE("demo: " << stances << " stances, below floor "
                              << numberAfter(d.out, "max foot below floor (every frame): ")
                              << " mm, slide worst " << worst << " mm, mean " << mean << " mm");
  BOOST_TEST(stances >= 6.0);
  BOOST_TEST(numberAfter(d.out, "flat phases: ") >= 6.0);
  BOOST_TEST(numberAfter(d.out, "max foot below floor (every frame): ") <= 1.0);
  BOOST_TEST(worst <= 10.0);
  BOOST_TEST(mean <= 4.0);
  const kiip::io::BvhFile actor = kiip::io::readBvh(at("demo/actor.bvh"));
  const kiip::io::BvhFile character = kiip::io::readBvh(at("demo/kiip_demo_character.bvh"));
  BOOST_TEST(character.frames == actor.frames);
  BOOST_TEST(character.joints.size() > actor.joints.size() + 20);  // fingers, spine, rolls
  // A character of other proportions: the hips lower than the actor's.
  BOOST_TEST(numberAfter(d.out, "root scale: ") < 0.95);
  // And a character file instead.
  writeCharacter("demo/tall.bvh", {.scale = 1.3});
  const Run f = runKiip("demo --gym 6 --performance 3 --bvh demo/actor2.bvh --character demo/tall.bvh");
  BOOST_TEST_REQUIRE(f.code == 0, f.err);
  BOOST_TEST(contains(f.out, "character: 'demo/tall.bvh'"), f.out);
  BOOST_TEST(std::abs(numberAfter(f.out, "root scale: ") - 1.3) < 0.01);
}

#else

BOOST_AUTO_TEST_CASE(the_kiip_tool_is_not_built) {
  BOOST_TEST_MESSAGE("KIIP_BUILD_EXAMPLES is off: the kiip tool is not built, nothing to run");
  BOOST_TEST(true);
}

#endif
