// SPDX-License-Identifier: MIT
// `kiip calibrate` (issue 11): a skeleton of three rigid limbs written as TRC trials by the
// test, each joint moved in its own trial; every joint calibrated from the trial that moves
// it (centres to a micrometre), a joint no trial moves reported and never solved, the saved
// calibration solving another take through `kiip solve --load-calibration`, markers a take
// lacks dropped or failing with their limb, and every usage error with its exact message.
#include <kiip/io/trc.hpp>

#include <boost/test/unit_test.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#ifdef KIIP_CLI_PATH

#include <kiip_cli.hpp>

namespace {

namespace fs = std::filesystem;
using kiip::Vec3d;

kiip::test::KiipCli& cli() {
  static kiip::test::KiipCli c("cli_calibrate");
  return c;
}
std::string in(const std::string& name) { return cli().at(name); }
using kiip::test::slurp;
using Run = kiip::test::CliRun;
Run runKiip(const std::string& args) { return cli().run(args); }

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The skeleton: limb a (root) with 4 markers, b with 3, c with 3; joint ab at (0, 0.5, 0),
// joint bc at (0, 0.1, 0) (metres, y-up, the TRC's own axes).
const Vec3d ab(0.0, 0.5, 0.0);
const Vec3d bc(0.0, 0.1, 0.0);
const std::vector<std::pair<std::string, Vec3d>> markersA{{"A1", {0.1, 0.8, 0.05}},
                                                          {"A2", {-0.1, 0.8, 0.05}},
                                                          {"A3", {0.0, 0.9, -0.1}},
                                                          {"A4", {0.05, 0.7, 0.1}}};
const std::vector<std::pair<std::string, Vec3d>> markersB{
    {"B1", {0.06, 0.35, 0.03}}, {"B2", {-0.05, 0.3, 0.04}}, {"B3", {0.0, 0.25, -0.06}}};
const std::vector<std::pair<std::string, Vec3d>> markersC{
    {"C1", {0.04, 0.0, 0.02}}, {"C2", {-0.05, 0.02, 0.05}}, {"C3", {0.0, -0.05, -0.04}}};

Eigen::Matrix3d rotation(double t, double amplitude) {
  // Rotations about every axis, so that a ball joint's centre is fixed in all directions.
  return (Eigen::AngleAxisd(amplitude * std::sin(t), Vec3d::UnitX()) *
          Eigen::AngleAxisd(amplitude * std::sin(1.7 * t + 0.5), Vec3d::UnitZ()) *
          Eigen::AngleAxisd(0.5 * amplitude * std::sin(2.3 * t), Vec3d::UnitY()))
      .toRotationMatrix();
}

/// A TRC trial (millimetres): `moving` 0 keeps everything still, 1 moves b (and c with it)
/// about ab, 2 moves c about bc. `skip` labels are left out of the file.
void writeTrial(const std::string& name, int moving, const std::vector<std::string>& skip = {}) {
  kiip::io::MarkerTrajectories t;
  t.rate = 100.0;
  t.units = "mm";
  std::vector<std::pair<std::string, Vec3d>> all;
  for (const auto* limb : {&markersA, &markersB, &markersC})
    for (const auto& m : *limb) {
      bool skipped = false;
      for (const auto& s : skip) skipped = skipped || s == m.first;
      if (!skipped) all.push_back(m);
    }
  for (const auto& m : all) t.labels.push_back(m.first);
  const int frames = 400;
  t.xyz.resize(static_cast<std::size_t>(frames) * all.size() * 3);
  for (int f = 0; f < frames; ++f) {
    const double time = f / t.rate;
    const Eigen::Matrix3d rb = moving == 1 ? rotation(3.0 * time, 0.6) : Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d rc = moving == 2 ? rb * rotation(2.5 * time + 1.0, 0.6) : rb;
    const Vec3d bc_now = ab + rb * (bc - ab);
    for (std::size_t k = 0; k < all.size(); ++k) {
      const char limb = all[k].first[0];
      const Vec3d p = all[k].second;
      const Vec3d q = limb == 'A' ? p : limb == 'B' ? Vec3d(ab + rb * (p - ab)) : Vec3d(bc_now + rc * (p - bc));
      t.setPoint(static_cast<std::size_t>(f), k, q * 1000.0);
    }
  }
  kiip::io::writeTrc(in(name), t);
}

void writeSet(const std::string& name, const std::string& extra_a = "", const std::string& extra_b = "") {
  std::ofstream(in(name)) << "# three rigid limbs\na: A1 A2 A3 A4" << extra_a << "\nb: B1 B2 B3"
                          << extra_b << "\nc: C1 C2 C3\njoint ab: a b\njoint bc: b c\n";
}

struct Fixture {
  Fixture() {
    static bool done = false;
    if (done) return;
    writeTrial("static.trc", 0);
    writeTrial("move_ab.trc", 1);
    writeTrial("move_bc.trc", 2);
    writeTrial("walk.trc", 2);
    writeTrial("no_a4.trc", 1, {"A4"});
    writeSet("abc.markers");
    done = true;
  }
};

/// The JSON's "centre_base_pose" of joint `name`, parsed from the report's text.
Vec3d centreOf(const std::string& json, const std::string& name) {
  const std::size_t at = json.find("\"name\": \"" + name + "\"");
  BOOST_TEST_REQUIRE(at != std::string::npos, name);
  const std::size_t c = json.find("\"centre_base_pose\": [", at);
  BOOST_TEST_REQUIRE(c != std::string::npos);
  std::istringstream s(json.substr(c + 21));
  Vec3d v;
  char comma = 0;
  s >> v.x() >> comma >> v.y() >> comma >> v.z();
  return v;
}

void usage(const std::string& args, const std::string& message) {
  BOOST_TEST_CONTEXT("kiip " << args) {
    const Run r = runKiip(args);
    BOOST_TEST(r.code == 2);
    BOOST_TEST(r.out.empty());
    BOOST_TEST(r.err == "kiip calibrate: " + message + "\nTry 'kiip calibrate --help'.\n");
  }
}

void failed(const std::string& args, const std::string& message) {
  BOOST_TEST_CONTEXT("kiip " << args) {
    const Run r = runKiip(args);
    BOOST_TEST(r.code == 1);
    BOOST_TEST(r.err == message + "\n");
  }
}

}  // namespace

BOOST_FIXTURE_TEST_SUITE(kiip_calibrate, Fixture)

BOOST_AUTO_TEST_CASE(help_and_usage_errors_have_exact_messages) {
  const Run help = runKiip("calibrate --help");
  BOOST_TEST(help.code == 0);
  BOOST_TEST(has(help.out, "usage: kiip calibrate --markerset FILE TRIAL[:START:END]..."));
  BOOST_TEST(has(runKiip("--help").out, "calibrate"));
  usage("calibrate", "no TRIAL file given");
  usage("calibrate a.trc", "--markerset FILE is required");
  usage("calibrate a.trc --markerset m", "--save-calibration FILE is required");
  usage("calibrate a.txt --markerset m --save-calibration o.kcal",
        "'a.txt': a trial must be a .c3d or .trc file, optionally with :START:END in seconds");
  usage("calibrate a.trc:2:1 --markerset m --save-calibration o.kcal",
        "'a.trc:2:1': END must be after START");
  usage("calibrate a.trc:x:1 --markerset m --save-calibration o.kcal",
        "'a.trc:x:1': START: expected a number, found 'x'");
  usage("calibrate a.trc --markerset m --save-calibration o.kcal --base-pose 3",
        "--base-pose: expected TRIAL:SECONDS, found '3'");
  usage("calibrate a.trc --markerset m --save-calibration o.kcal --base-pose s.trc:-1",
        "--base-pose: SECONDS must not be negative");
  usage("calibrate a.trc --markerset m --save-calibration o.kcal --base-pose s.txt:1",
        "--base-pose: 's.txt' must be a .c3d or .trc file");
  usage("calibrate a.trc --markerset m --save-calibration o.kcal --frob 1",
        "unknown option '--frob'");
}

BOOST_AUTO_TEST_CASE(each_joint_from_the_trial_that_moves_it_then_a_walk_is_solved) {
  const Run r = runKiip("calibrate --markerset abc.markers move_ab.trc move_bc.trc:0.5:4 "
                     "--base-pose static.trc:0 --save-calibration abc.kcal --report abc.json");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(r.err.empty());
  BOOST_TEST(has(r.out, "skeleton: 3 limbs, 2 joints, 10 markers, from abc.markers"), r.out);
  BOOST_TEST(has(r.out, "base pose: static.trc frame 0 (0 s)"), r.out);
  BOOST_TEST(has(r.out, "calibration: 3 trial(s), 1150 frames"), r.out);
  BOOST_TEST(has(r.out, "wrote abc.kcal (calibration)"), r.out);
  BOOST_TEST(has(r.out, "wrote abc.json (report, mm)"), r.out);
  // ab from move_ab only, bc from the range of move_bc only.
  BOOST_TEST(has(r.out, "move_ab.trc\n"), r.out);
  BOOST_TEST(has(r.out, "move_bc.trc 0.5-4 s\n"), r.out);
  const std::string json = slurp(in("abc.json"));
  BOOST_TEST((centreOf(json, "ab") - ab * 1000.0).norm() < 1e-3, json);
  BOOST_TEST((centreOf(json, "bc") - bc * 1000.0).norm() < 1e-3, json);
  BOOST_TEST(has(json, "\"trials\": [\"move_ab.trc\"]"));
  BOOST_TEST(has(json, "\"trials\": [\"move_bc.trc 0.5-4 s\"]"));
  const Run solve = runKiip("solve walk.trc --markerset abc.markers --load-calibration abc.kcal "
                         "--joints walk.csv");
  BOOST_TEST_REQUIRE(solve.code == 0, solve.err);
  BOOST_TEST(has(solve.out, "joint coverage: 100.00% (800 of 800 joint-frames)"), solve.out);
}

BOOST_AUTO_TEST_CASE(a_joint_no_trial_moves_is_reported_and_never_solved) {
  const Run r = runKiip("calibrate --markerset abc.markers static.trc move_ab.trc "
                     "--save-calibration ab_only.kcal --report ab_only.json");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(has(r.out, "base pose: static.trc, frame 0 of the trial"), r.out);
  BOOST_TEST(has(r.out, "warning: bc: no trial moved it (largest range 0 deg); left "
                        "uncalibrated, never solved"), r.out);
  BOOST_TEST(has(slurp(in("ab_only.json")), "\"calibrated\": false"));
  const Run solve = runKiip("solve walk.trc --markerset abc.markers --load-calibration ab_only.kcal");
  BOOST_TEST_REQUIRE(solve.code == 0, solve.err);
  BOOST_TEST(has(solve.out, "joint coverage: 50.00% (400 of 800 joint-frames)"), solve.out);
  BOOST_TEST(has(solve.out, "    bc                     0.00%"), solve.out);
}

BOOST_AUTO_TEST_CASE(markers_the_trials_lack_are_dropped_or_fail_naming_the_limb) {
  // A4 is in no trial: dropped from a (4 -> 3 markers), said so, remembered in the
  // calibration so that a solve of a take that has A4 uses the calibrated skeleton.
  const Run r = runKiip("calibrate --markerset abc.markers no_a4.trc --save-calibration no_a4.kcal");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(has(r.out, "warning: 'no_a4.trc': 'A4' (a) is not in the file; its limb keeps 3 of 4 "
                        "markers; dropped from it\n"), r.out);
  BOOST_TEST(has(r.out, "skeleton: 3 limbs, 2 joints, 9 markers"), r.out);
  BOOST_TEST(has(slurp(in("no_a4.kcal")), "# kiip dropped labels: A4\n"));
  const Run solve = runKiip("solve walk.trc --markerset abc.markers --load-calibration no_a4.kcal");
  BOOST_TEST(solve.code == 0, solve.err);
  BOOST_TEST(has(solve.out, "skeleton: 3 limbs, 2 joints, 9 markers"), solve.out);
  // A take without A4 solved with a calibration that has it: missing in every frame.
  const Run lacking = runKiip("solve no_a4.trc --markerset abc.markers --load-calibration abc.kcal");
  BOOST_TEST(lacking.code == 0, lacking.err);
  BOOST_TEST(has(lacking.out, "warning: 'no_a4.trc': 'A4' (a) is not in the file; its limb keeps 3 "
                              "of 4 markers; missing in every frame of the solve\n"), lacking.out);
  // kiip solve --gym drops it too.
  const Run gym = runKiip("solve no_a4.trc --markerset abc.markers --gym 0:4");
  BOOST_TEST(gym.code == 0, gym.err);
  BOOST_TEST(has(gym.out, "'A4' (a) is not in the file; its limb keeps 3 of 4 markers; dropped from it"));
  // A limb left with 2 markers: the run fails naming the limb and the label.
  writeSet("abc_b4.markers", "", " B4");
  writeSet("abc_typo.markers", "", "");
  {
    std::string set = slurp(in("abc.markers"));
    set.replace(set.find("B2"), 2, "B9");
    std::ofstream(in("abc_typo.markers")) << set;
  }
  failed("calibrate --markerset abc_typo.markers move_ab.trc --save-calibration x.kcal",
         "kiip calibrate: 'move_ab.trc': limb 'b' keeps 2 of 3 markers without 'B9' (not in the "
         "file); a rigid fit needs 3");
  failed("solve move_ab.trc --markerset abc_typo.markers --gym 0:4",
         "kiip solve: 'move_ab.trc': limb 'b' keeps 2 of 3 markers without 'B9' (not in the "
         "file); a rigid fit needs 3");
  // B4 is absent but b keeps its 3.
  const Run b4 = runKiip("calibrate --markerset abc_b4.markers move_ab.trc move_bc.trc "
                      "--save-calibration b4.kcal");
  BOOST_TEST(b4.code == 0, b4.err);
  BOOST_TEST(has(b4.out, "warning: every trial: 'B4' (b) is not in the file; its limb keeps 3 of 4 "
                         "markers; dropped from it\n"), b4.out);
}

BOOST_AUTO_TEST_CASE(a_fullbody_marker_set_calibrates_from_two_ranges_of_a_synthetic_gym) {
  const Run synth = runKiip("synth fb.c3d --markerset fb.markers --truth fb.csv --gym 8 --performance 3");
  BOOST_TEST_REQUIRE(synth.code == 0, synth.err);
  const Run r = runKiip("calibrate --markerset fb.markers fb.c3d:0:4 fb.c3d:4:8 --save-calibration fb.kcal");
  BOOST_TEST_REQUIRE(r.code == 0, r.err);
  BOOST_TEST(has(r.out, "calibration: 2 trial(s), 960 frames"), r.out);
  BOOST_TEST(has(slurp(in("fb.kcal")), "\ntopology FullBody\n"));
  const Run solve = runKiip("solve fb.c3d --markerset fb.markers --load-calibration fb.kcal");
  BOOST_TEST_REQUIRE(solve.code == 0, solve.err);
  BOOST_TEST(has(solve.out, "joint coverage: 100.00% (21120 of 21120 joint-frames)"), solve.out);
}

BOOST_AUTO_TEST_CASE(failed_calibrations_are_one_line) {
  failed("calibrate --markerset abc.markers missing.trc --save-calibration x.kcal",
         "kiip calibrate: cannot open 'missing.trc' for reading");
  failed("calibrate --markerset abc.markers move_ab.trc:10:20 --save-calibration x.kcal",
         "kiip calibrate: 'move_ab.trc:10:20': the range starts after the last frame (3.990000 s)");
  failed("calibrate --markerset abc.markers move_ab.trc --base-pose static.trc:10 "
         "--save-calibration x.kcal",
         "kiip calibrate: no base pose: no frame of 'static.trc' at or after 10.000000 s has "
         "every marker of the marker set visible");
}

BOOST_AUTO_TEST_SUITE_END()

#endif
