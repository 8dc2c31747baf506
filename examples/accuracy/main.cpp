// SPDX-License-Identifier: MIT
// kiip_accuracy: calibrates and solves the arm jig of the original design's accuracy
// experiment and the full-body synthetic actor, measures every joint against the exact
// ground truth, and prints the tables of docs/accuracy.md (Markdown, to stdout).
//
//   kiip_accuracy [--seeds N]     N seeds per height for the full-body sweep (default 5)
//   kiip_accuracy --harder        only the harder actor's table (issue 12)
#include <kiip/calibration/trials.hpp>
#include <kiip/analysis/precision_bound.hpp>
#include <kiip/calibration/base_pose.hpp>
#include <kiip/calibration/calibrate.hpp>
#include <kiip/filter/causal.hpp>
#include <kiip/rotation/rotation.hpp>
#include <kiip/solve/solver.hpp>
#include <kiip/synth/actor.hpp>
#include <kiip/synth/arm_jig.hpp>
#include <kiip/synth/shown_markers.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace {

using kiip::ArmJig;
using kiip::FullBody;
using kiip::JointWarning;
using kiip::Quality;
using kiip::SvdRotation;
using kiip::TriangleRotation;
using kiip::Vec3d;
using kiip::synth::ActorOptions;
using Body = kiip::TopologyTraits<FullBody>;
using Jig = kiip::TopologyTraits<ArmJig>;

template <class R>
constexpr const char* rotationName() {
  return std::is_same_v<R, SvdRotation> ? "SVD" : "triangle";
}
template <class S>
constexpr const char* scalarName() {
  return std::is_same_v<S, double> ? "double" : "float";
}

const char* warningName(JointWarning w) {
  switch (w) {
    case JointWarning::None: return "none";
    case JointWarning::TooFewFrames: return "too few frames";
    case JointWarning::Unmoved: return "unmoved";
    case JointWarning::OneAxis: return "one axis";
    case JointWarning::Weak: return "weak";
    case JointWarning::Uncertain: return "uncertain";
    case JointWarning::NotCalibrated: return "not calibrated";
  }
  return "?";
}

double distanceFromLine(const Vec3d& point, const Vec3d& on_line, const Vec3d& direction) {
  const Vec3d offset = point - on_line;
  return (offset - offset.dot(direction) * direction).norm();
}

/// Prints a number in a table cell: fixed decimals, or scientific below 0.001 so that
/// "exact to rounding" stays visible as such.
std::string cell(double value, int decimals = 2) {
  char text[32];
  if (value != 0.0 && std::abs(value) < 1e-3)
    std::snprintf(text, sizeof text, "%.0e", value);
  else
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

// ───────────────────────────── the arm jig (original §7.1) ─────────────────────────────

struct JigRun {
  kiip::Status status;
  kiip::CalibrationReport<ArmJig> report;
  std::array<double, Jig::jointCount> meanMm{};
  std::array<double, Jig::jointCount> maxMm{};
  double elbowOffAxisMeanMm = 0.0;  ///< hinge test: solved elbow to the true flexion axis
  double elbowOffAxisMaxMm = 0.0;
};

constexpr std::size_t jig_elbow = 1;

/// The true flexion axis of a hinge in template coordinates, from the ground truth.
template <class Test>
Vec3d hingeAxis(const Test& test, std::size_t joint, std::size_t begin, std::size_t end) {
  for (std::size_t k = begin; k < end; ++k) {
    const Eigen::AngleAxisd relative(test.template truth<double>(k).localRotation[joint]);
    if (relative.angle() > 0.3) return relative.axis();
  }
  return Vec3d::Zero();
}

template <class S, class Rotation>
JigRun runJig(const kiip::synth::ArmJigTest& test) {
  using Frame = kiip::MarkerFrame<S, Jig::markerCount>;
  JigRun run;
  Frame base;
  test.frame(test.basePoseFrame(), base);
  std::vector<Frame> gym(test.gymEnd() - test.gymBegin());
  for (std::size_t k = 0; k < gym.size(); ++k) test.frame(test.gymBegin() + k, gym[k]);
  kiip::Calibration<S, ArmJig> calibration;
  run.status = kiip::calibrate<Rotation>(base, std::span<const Frame>(gym), calibration, run.report);
  if (!run.status) return run;
  const Vec3d axis = test.hingeElbow()
                         ? hingeAxis(test, jig_elbow, test.gymBegin(), test.gymEnd())
                         : Vec3d::Zero();
  const kiip::ActorSolver<S, ArmJig, Rotation> solver(calibration);
  kiip::ActorPose<S, ArmJig> pose;
  Frame frame;
  std::array<long, Jig::jointCount> counted{};
  for (std::size_t k = test.evaluationBegin(); k < test.frameCount(); ++k) {
    test.frame(k, frame);
    if (!solver.solve(frame, pose)) continue;
    const auto truth = test.truth<double>(k);
    for (std::size_t j = 0; j < Jig::jointCount; ++j) {
      if (pose.joints[j].quality != Quality::Calculated) continue;
      const Vec3d solved = pose.joints[j].position.template cast<double>();
      const double error = (solved - truth.joints[j]).norm() * 1e3;
      run.meanMm[j] += error;
      run.maxMm[j] = std::max(run.maxMm[j], error);
      ++counted[j];
      if (j == jig_elbow && test.hingeElbow()) {
        const double off =
            distanceFromLine(solved, truth.joints[j], truth.limbRotation[1] * axis) * 1e3;
        run.elbowOffAxisMeanMm += off;
        run.elbowOffAxisMaxMm = std::max(run.elbowOffAxisMaxMm, off);
      }
    }
  }
  for (std::size_t j = 0; j < Jig::jointCount; ++j)
    if (counted[j] > 0) run.meanMm[j] /= static_cast<double>(counted[j]);
  if (counted[jig_elbow] > 0) run.elbowOffAxisMeanMm /= static_cast<double>(counted[jig_elbow]);
  return run;
}

/// Per test: means averaged over the seeds, maxima the worst over the seeds.
struct JigSummary {
  std::array<std::array<double, 3>, 5> mean{}, max{};
  std::array<double, 5> offAxisMean{}, offAxisMax{};
  std::array<std::string, 5> warnings;  ///< of the first seed
  bool ok = true;
};

template <class S, class Rotation>
JigSummary jigSummary(double noise_mm, const std::vector<std::uint64_t>& seeds) {
  JigSummary out;
  for (const std::uint64_t seed : seeds) {
    const kiip::synth::ArmJigExperiment jig(seed, noise_mm);
    for (std::size_t i = 0; i < jig.testCount(); ++i) {
      const JigRun run = runJig<S, Rotation>(jig.test(i));
      if (!run.status) {
        const std::string_view reason = run.status.reason();
        std::printf("arm jig test %zu failed to calibrate: %.*s\n", i + 1,
                    static_cast<int>(reason.size()), reason.data());
        out.ok = false;
        continue;
      }
      for (std::size_t j = 0; j < 3; ++j) {
        out.mean[i][j] += run.meanMm[j] / static_cast<double>(seeds.size());
        out.max[i][j] = std::max(out.max[i][j], run.maxMm[j]);
      }
      out.offAxisMean[i] += run.elbowOffAxisMeanMm / static_cast<double>(seeds.size());
      out.offAxisMax[i] = std::max(out.offAxisMax[i], run.elbowOffAxisMaxMm);
      if (seed == seeds.front()) {
        for (std::size_t j = 0; j < Jig::jointCount; ++j) {
          if (run.report.joints[j].warning == JointWarning::None) continue;
          if (!out.warnings[i].empty()) out.warnings[i] += ", ";
          out.warnings[i] += std::string(Jig::jointName(j)) + " " +
                             warningName(run.report.joints[j].warning);
        }
      }
    }
  }
  return out;
}

void printJigTables() {
  const std::vector<std::uint64_t> one{1};
  const std::vector<std::uint64_t> four{1, 2, 3, 4};
  std::printf("## A. The arm jig (original design §7.1, Table 3)\n\n");
  std::printf("Averages over the five tests of each joint's mean error on the evaluation part,\n"
              "in mm; noisy rows also averaged over seeds 1-4. \"largest\" is the largest\n"
              "single joint-frame error of any test and seed. The elbow column counts test 5's\n"
              "hinge elbow as solved (its centre sits on the true axis, 14.6 mm along it from\n"
              "the jig's nominal centre), the next leaves it out; the last column is that\n"
              "elbow's distance from its true axis, mean over frames.\n\n");
  std::printf("| source | rotation | scalar | noise | shoulder | elbow | elbow, tests 1-4 | wrist | largest | largest without test 5's elbow | test 5 elbow off axis |\n");
  std::printf("| --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  std::printf("| original, Table 3 | not stated | not stated | none stated | 5.8 | 10.0 | - | 11.2 | 13.5 | - | - |\n");
  std::array<JigSummary, 4> detail;  // SVD 0, SVD 1 mm, triangle 0, triangle 1 mm (double)
  auto row = [&](const char* rotation, const char* scalar, double noise, const JigSummary& s) {
    std::array<double, 3> average{};
    double ball_elbow = 0.0, largest = 0.0, largest_ball = 0.0;
    for (std::size_t i = 0; i < 5; ++i)
      for (std::size_t j = 0; j < 3; ++j) {
        average[j] += s.mean[i][j] / 5.0;
        largest = std::max(largest, s.max[i][j]);
        if (i == 4 && j == jig_elbow) continue;
        largest_ball = std::max(largest_ball, s.max[i][j]);
        if (j == jig_elbow) ball_elbow += s.mean[i][j] / 4.0;
      }
    std::printf("| Kiip | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", rotation, scalar,
                noise == 0.0 ? "none" : (noise == 0.5 ? "0.5 mm" : "1 mm"),
                cell(average[0]).c_str(), cell(average[1]).c_str(), cell(ball_elbow).c_str(),
                cell(average[2]).c_str(), cell(largest).c_str(), cell(largest_ball).c_str(),
                cell(s.offAxisMean[4], 3).c_str());
  };
  auto both_scalars = [&]<class Rotation>(std::size_t slot) {
    for (const double noise : {0.0, 0.5, 1.0}) {
      const auto& seeds = noise == 0.0 ? one : four;
      const JigSummary d = jigSummary<double, Rotation>(noise, seeds);
      row(rotationName<Rotation>(), "double", noise, d);
      if (noise == 0.0) detail[slot] = d;
      if (noise == 1.0) detail[slot + 1] = d;
      if (noise != 0.5) row(rotationName<Rotation>(), "float", noise, jigSummary<float, Rotation>(noise, seeds));
    }
  };
  both_scalars.template operator()<SvdRotation>(0);
  both_scalars.template operator()<TriangleRotation>(2);

  std::printf("\nPer test, double: mean / max error of shoulder, elbow, wrist (mm); the 1 mm\n"
              "rows average the means and take the worst maxima over seeds 1-4. Warnings are\n"
              "the calibration report's (SVD, seed 1).\n\n");
  std::printf("| test | noise | SVD mean | SVD max | triangle mean | triangle max | report |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  const kiip::synth::ArmJigExperiment names(1, 0.0);
  auto triple = [](const std::array<double, 3>& v) {
    return cell(v[0]) + " / " + cell(v[1]) + " / " + cell(v[2]);
  };
  for (std::size_t i = 0; i < 5; ++i) {
    for (std::size_t n = 0; n < 2; ++n) {
      const JigSummary& svd = detail[n];
      const JigSummary& tri = detail[2 + n];
      std::printf("| %zu %.*s | %s | %s | %s | %s | %s | %s |\n", i + 1,
                  static_cast<int>(names.test(i).name().size()), names.test(i).name().data(),
                  n == 0 ? "none" : "1 mm", triple(svd.mean[i]).c_str(),
                  triple(svd.max[i]).c_str(), triple(tri.mean[i]).c_str(),
                  triple(tri.max[i]).c_str(),
                  svd.warnings[i].empty() ? "-" : svd.warnings[i].c_str());
    }
  }
  std::printf("\nTest 5's hinge elbow, distance of the solved elbow from the true flexion axis"
              " (mm, mean / max over frames): SVD none %s / %s, 1 mm %s / %s; triangle none "
              "%s / %s, 1 mm %s / %s.\n\n",
              cell(detail[0].offAxisMean[4], 3).c_str(), cell(detail[0].offAxisMax[4], 3).c_str(),
              cell(detail[1].offAxisMean[4], 3).c_str(), cell(detail[1].offAxisMax[4], 3).c_str(),
              cell(detail[2].offAxisMean[4], 3).c_str(), cell(detail[2].offAxisMax[4], 3).c_str(),
              cell(detail[3].offAxisMean[4], 3).c_str(), cell(detail[3].offAxisMax[4], 3).c_str());
}

// ───────────────────────────── the full-body actor ─────────────────────────────

struct WorstFrame {
  double errorMm = 0.0;
  std::size_t joint = 0;
  std::size_t frame = 0;
};

struct BodyRun {
  kiip::Status status;
  kiip::CalibrationReport<FullBody> report;
  kiip::Calibration<double, FullBody> calibration;
  bool basePoseFound = false;  ///< the search found the actor's base pose (not frame 0)
  double meanMm = 0.0;
  double maxMm = 0.0;
  double coverage = 0.0;
  long over10 = 0;  ///< joint-frames above 10 mm
  long jointFrames = 0;
  WorstFrame worst;
  double kneeCentreOffAxisMm = 0.0;  ///< hinge knees: calibrated centres from the true axis
  /// The same, with the true axis carried into each limb's calibrated template frame, so the
  /// millimetres by which noise shifts the templates' anchor at the knee (the rigid fit to the
  /// noisy base pose) are not counted against the joint-centre method.
  double kneeCentreOffAlignedAxisMm = 0.0;
  double kneeSolvedOffAxisMm = 0.0;  ///< hinge knees: solved knees from the true axis, max
  double kneeAlongAxisMm = 0.0;      ///< hinge knees: calibrated centre along the axis, max |.|
};

constexpr std::array<std::size_t, 2> knees{11, 14};
static_assert(Body::jointName(knees[0]) == "knee_l" && Body::jointName(knees[1]) == "knee_r");

template <class S, class Rotation>
BodyRun runBody(const kiip::synth::Actor& actor) {
  using Frame = kiip::MarkerFrame<S, Body::markerCount>;
  BodyRun run;
  // What the pipeline would have captured: everything up to the gym's end; the base pose is
  // searched for, as a host would (the lead-in frames each hide a marker).
  std::vector<Frame> captured(actor.gymEnd());
  for (std::size_t k = 0; k < captured.size(); ++k) actor.frame(k, captured[k]);
  const auto base = kiip::findBasePose(std::span<const Frame>(captured));
  run.basePoseFound = base.has_value() && *base == actor.basePoseFrame();
  if (!base) {
    run.status = {kiip::StatusCode::InvalidInput, "no base pose"};
    return run;
  }
  const std::span<const Frame> gym(captured.data() + actor.gymBegin(),
                                   actor.gymEnd() - actor.gymBegin());
  kiip::Calibration<S, FullBody> calibration;
  run.status = kiip::calibrate<Rotation>(captured[*base], gym, calibration, run.report);
  if (!run.status) return run;
  run.calibration = calibration.template cast<double>();

  std::array<Vec3d, 2> axis{};
  if (actor.options().hingeKnees) {
    for (std::size_t i = 0; i < knees.size(); ++i) {
      const std::size_t j = knees[i];
      axis[i] = hingeAxis(actor, j, actor.gymBegin(), actor.gymEnd());
      for (const bool in_parent : {true, false}) {
        const Vec3d& c = in_parent ? run.calibration.jointInParent[j] : run.calibration.jointInChild[j];
        run.kneeCentreOffAxisMm = std::max(
            run.kneeCentreOffAxisMm, distanceFromLine(c, actor.restJoint(j), axis[i]) * 1e3);
        run.kneeAlongAxisMm =
            std::max(run.kneeAlongAxisMm, std::abs((c - actor.restJoint(j)).dot(axis[i])) * 1e3);
        // True base-pose coordinates -> this limb's calibrated template coordinates.
        const auto limb = static_cast<std::size_t>(in_parent ? Body::jointParent[j] : Body::jointChild[j]);
        kiip::LimbPoints<double, 4> points;
        points.size = Body::limbMarkers[limb];
        for (int m = 0; m < points.size; ++m) {
          const auto marker = static_cast<std::size_t>(Body::markerOffset[limb] + m);
          points.reference[static_cast<std::size_t>(m)] = actor.restMarker(marker);
          points.observed[static_cast<std::size_t>(m)] = run.calibration.markerTemplate[marker];
          points.visible[static_cast<std::size_t>(m)] = true;
        }
        kiip::RigidFit<double> to_template;
        if (SvdRotation::fit(points, to_template))
          run.kneeCentreOffAlignedAxisMm = std::max(
              run.kneeCentreOffAlignedAxisMm,
              distanceFromLine(c, to_template.rotation * actor.restJoint(j) + to_template.translation,
                               to_template.rotation * axis[i]) * 1e3);
      }
    }
  }

  const kiip::ActorSolver<S, FullBody, Rotation> solver(calibration);
  kiip::ActorPose<S, FullBody> pose;
  Frame frame;
  double sum = 0.0;
  long calculated = 0;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, frame);
    (void)solver.solve(frame, pose);
    const auto truth = actor.truth<double>(k);
    for (std::size_t j = 0; j < Body::jointCount; ++j) {
      ++run.jointFrames;
      if (pose.joints[j].quality != Quality::Calculated) continue;
      const Vec3d solved = pose.joints[j].position.template cast<double>();
      const double error = (solved - truth.joints[j]).norm() * 1e3;
      ++calculated;
      sum += error;
      run.maxMm = std::max(run.maxMm, error);
      if (error > 10.0) ++run.over10;
      if (error > run.worst.errorMm) run.worst = {error, j, k};
    }
    if (actor.options().hingeKnees) {
      for (std::size_t i = 0; i < knees.size(); ++i) {
        const std::size_t j = knees[i];
        if (pose.joints[j].quality != Quality::Calculated) continue;
        const auto thigh = static_cast<std::size_t>(Body::jointParent[j]);
        run.kneeSolvedOffAxisMm = std::max(
            run.kneeSolvedOffAxisMm,
            distanceFromLine(pose.joints[j].position.template cast<double>(), truth.joints[j],
                             truth.limbRotation[thigh] * axis[i]) * 1e3);
      }
    }
  }
  run.meanMm = calculated > 0 ? sum / static_cast<double>(calculated) : 0.0;
  run.coverage =
      run.jointFrames > 0 ? static_cast<double>(calculated) / static_cast<double>(run.jointFrames) : 0.0;
  return run;
}

struct GridPoint {
  std::uint64_t seed;
  double height;
};

std::vector<GridPoint> grid(int seeds) {
  std::vector<GridPoint> out;
  for (const double height : {1.5, 1.75, 2.0})
    for (int s = 1; s <= seeds; ++s) out.push_back({static_cast<std::uint64_t>(s), height});
  return out;
}

ActorOptions withPoint(ActorOptions options, const GridPoint& p) {
  options.seed = p.seed;
  options.height = p.height;
  options.leadInSeconds = 0.5;  // the base pose is not the first frame
  return options;
}

/// One row of the main table: a case, a policy and a scalar, over the whole grid.
struct Aggregate {
  int runs = 0;
  int holds = 0;
  int failedCalibrations = 0;
  int basePoseMissed = 0;
  double averageMean = 0.0;
  double worstMean = 0.0;
  double worstMax = 0.0;
  double worstCoverage = 1.0;
  long over10 = 0;
  long jointFrames = 0;
};

/// A run in which a requirement does not hold, for the detail table.
struct Failure {
  std::string caseName;
  const char* rotation;
  ActorOptions options;
  GridPoint point;
  BodyRun run;
};

template <class S, class Rotation>
Aggregate sweep(const char* case_name, const ActorOptions& options,
                const std::vector<GridPoint>& points,
                const std::function<bool(const BodyRun&)>& requirement,
                std::vector<Failure>* failures = nullptr) {
  Aggregate a;
  for (const GridPoint& p : points) {
    const kiip::synth::Actor actor(withPoint(options, p));
    const BodyRun run = runBody<S, Rotation>(actor);
    ++a.runs;
    if (!run.basePoseFound) ++a.basePoseMissed;
    if (!run.status) {
      ++a.failedCalibrations;
      continue;
    }
    a.averageMean += run.meanMm;
    a.worstMean = std::max(a.worstMean, run.meanMm);
    a.worstMax = std::max(a.worstMax, run.maxMm);
    a.worstCoverage = std::min(a.worstCoverage, run.coverage);
    a.over10 += run.over10;
    a.jointFrames += run.jointFrames;
    if (requirement(run))
      ++a.holds;
    else if (failures)
      failures->push_back({case_name, rotationName<Rotation>(), options, p, run});
  }
  const int calibrated = a.runs - a.failedCalibrations;
  if (calibrated > 0) a.averageMean /= calibrated;
  return a;
}

void printAggregate(const char* name, const char* rotation, const char* scalar,
                    const char* requirement, const Aggregate& a) {
  std::printf("| %s | %s | %s | %s | %s | %s | %.2f | %s | %d/%d |\n", name, rotation, scalar,
              cell(a.averageMean, 3).c_str(), cell(a.worstMean, 3).c_str(),
              cell(a.worstMax, 3).c_str(), a.worstCoverage * 100.0, requirement, a.holds, a.runs);
}

struct BodyCase {
  const char* name;
  const char* requirement;
  ActorOptions options;
  std::function<bool(const BodyRun&)> holds;
  bool doubleOnly = false;
  bool floatOnly = false;
};

void printBodyTables(int seeds) {
  const std::vector<GridPoint> points = grid(seeds);
  std::printf("## B. The full-body actor\n\n");
  std::printf("Every case runs on %zu actors: seeds 1-%d at heights 1.5, 1.75 and 2.0 m, each\n"
              "with a 0.5 s lead-in, so the base pose is searched for and is not the file's first\n"
              "frame; 20 s gym, errors over the 10 s performance (120 Hz, 16 joints: 19,200\n"
              "joint-frames per run). Calibrated and solved with the same rotation policy.\n"
              "\"mean\" is a run's mean over its calculated joint-frames; \"max\" its largest\n"
              "single joint-frame error.\n\n",
              points.size(), seeds);
  std::printf("| case | rotation | scalar | mean, average | mean, worst run | max, worst run | coverage %%, worst run | must hold | runs where it holds |\n");
  std::printf("| --- | --- | --- | ---: | ---: | ---: | ---: | --- | ---: |\n");

  const std::vector<BodyCase> cases{
      {"noise-free", "every joint <= 0.001 mm", {}, [](const BodyRun& r) {
         return r.maxMm <= 0.001 && r.coverage == 1.0;
       }, true},
      {"noise-free", "every joint <= 0.1 mm", {}, [](const BodyRun& r) {
         return r.maxMm <= 0.1 && r.coverage == 1.0;
       }, false, true},
      {"1 mm noise", "mean <= 1.5, max <= 5 mm", {.noiseMm = 1.0}, [](const BodyRun& r) {
         return r.meanMm <= 1.5 && r.maxMm <= 5.0;
       }},
      {"1 mm + 10 % dropout + 6 x 0.3 s occlusions", ">= 99.5 %, mean <= 1.8, max <= 10 mm",
       {.noiseMm = 1.0, .dropout = 0.10, .occlusions = 6, .occlusionSeconds = 0.3},
       [](const BodyRun& r) { return r.coverage >= 0.995 && r.meanMm <= 1.8 && r.maxMm <= 10.0; }},
      {"3 mm wobble + 0.5 mm noise", "mean <= 6 mm", {.noiseMm = 0.5, .tissueMm = 3.0},
       [](const BodyRun& r) { return r.meanMm <= 6.0; }},
  };
  std::vector<Failure> failures;
  std::array<Aggregate, 2> occluded{};  // double: SVD, triangle
  for (const BodyCase& bc : cases) {
    auto one = [&]<class S, class Rotation>() {
      constexpr bool is_double = std::is_same_v<S, double>;
      const Aggregate a = sweep<S, Rotation>(bc.name, bc.options, points, bc.holds,
                                             is_double ? &failures : nullptr);
      if (bc.options.occlusions > 0 && is_double)
        occluded[std::is_same_v<Rotation, SvdRotation> ? 0 : 1] = a;
      printAggregate(bc.name, rotationName<Rotation>(), scalarName<S>(), bc.requirement, a);
      if (a.failedCalibrations > 0 || a.basePoseMissed > 0)
        std::printf("| ^ %d calibrations failed, %d base poses missed | | | | | | | | |\n",
                    a.failedCalibrations, a.basePoseMissed);
    };
    if (!bc.floatOnly) {
      one.template operator()<double, SvdRotation>();
      one.template operator()<double, TriangleRotation>();
    }
    if (!bc.doubleOnly) {
      one.template operator()<float, SvdRotation>();
      one.template operator()<float, TriangleRotation>();
    }
  }

  std::printf("\n### Where a requirement does not hold\n\n");
  for (std::size_t r = 0; r < 2; ++r)
    std::printf("Dropout and occlusions, %s, double: %ld of %ld joint-frames above 10 mm "
                "(%.4f %%).\n",
                r == 0 ? "SVD" : "triangle", occluded[r].over10, occluded[r].jointFrames,
                100.0 * static_cast<double>(occluded[r].over10) /
                    static_cast<double>(std::max(1L, occluded[r].jointFrames)));
  std::printf("\nEvery run (double) in which its row's requirement fails. The worst joint-frame:\n"
              "its joint, time into the performance, the visible markers of the joint's parent\n"
              "and child limbs in that frame, and the limb under a whole-limb occlusion then.\n\n");
  std::printf("| case | rotation | seed | height | mean mm | max mm | frames > 10 mm | worst joint | at s | visible (parent/child) | occluded limb |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | --- | ---: | --- | --- |\n");
  for (const Failure& f : failures) {
    const kiip::synth::Actor actor(withPoint(f.options, f.point));
    kiip::MarkerFrame<double, Body::markerCount> frame;
    actor.frame(f.run.worst.frame, frame);
    auto visible = [&](std::size_t limb) {
      int n = 0;
      for (int i = 0; i < Body::limbMarkers[limb]; ++i)
        n += frame.markers[static_cast<std::size_t>(Body::markerOffset[limb] + i)].visible() ? 1 : 0;
      return n;
    };
    const auto parent = static_cast<std::size_t>(Body::jointParent[f.run.worst.joint]);
    const auto child = static_cast<std::size_t>(Body::jointChild[f.run.worst.joint]);
    std::string occluded_limb = "-";
    for (const auto& burst : actor.occlusionBursts())
      if (f.run.worst.frame >= burst.begin && f.run.worst.frame < burst.end)
        occluded_limb = std::string(Body::limbName(burst.limb));
    const std::string_view joint = Body::jointName(f.run.worst.joint);
    std::printf("| %s | %s | %llu | %.2f | %.3f | %.2f | %ld | %.*s | %.2f | %d/%d | %s |\n",
                f.caseName.c_str(), f.rotation, static_cast<unsigned long long>(f.point.seed),
                f.point.height, f.run.meanMm, f.run.maxMm, f.run.over10,
                static_cast<int>(joint.size()), joint.data(),
                static_cast<double>(f.run.worst.frame - actor.performanceBegin()) / actor.rate(),
                visible(parent), visible(child), occluded_limb.c_str());
  }
  if (failures.empty()) std::printf("| none | | | | | | | | | | |\n");

  // Hinge knees.
  std::printf("\n### Hinge knees\n\n");
  std::printf("The knees only flex (in every segment). \"centre off axis\" is the largest\n"
              "distance of a calibrated knee centre (both knees, both limbs' versions) from the\n"
              "true flexion axis, in template coordinates; \"aligned\" the same with the true\n"
              "axis carried into each limb's calibrated template frame (noise moves that frame's\n"
              "anchor, the fit to the noisy base pose, by up to a few mm at the knee); \"along axis\"\n"
              "how far along the axis the prior put the centre; \"solved off axis\" the largest\n"
              "distance of a solved knee from the true axis in any performance frame; \"mean\"\n"
              "the run's mean error over all joints. Worst over the runs.\n\n");
  std::printf("| noise | rotation | both knees flagged (one axis) | other joints flagged | centre off axis mm | aligned mm | along axis mm | solved off axis mm | mean mm | must hold |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n");
  for (const double noise : {0.0, 0.5, 1.0}) {
    auto hinge = [&]<class Rotation>() {
      ActorOptions options;
      options.hingeKnees = true;
      options.noiseMm = noise;
      int flagged = 0, others = 0, runs = 0;
      double off = 0.0, aligned = 0.0, along = 0.0, solved = 0.0, mean = 0.0;
      for (const GridPoint& p : points) {
        const kiip::synth::Actor actor(withPoint(options, p));
        const BodyRun run = runBody<double, Rotation>(actor);
        if (!run.status) continue;
        ++runs;
        bool both = true;
        for (std::size_t j = 0; j < Body::jointCount; ++j) {
          const bool knee = j == knees[0] || j == knees[1];
          const JointWarning w = run.report.joints[j].warning;
          if (knee) both = both && w == JointWarning::OneAxis;
          else if (w != JointWarning::None) ++others;
        }
        flagged += both ? 1 : 0;
        off = std::max(off, run.kneeCentreOffAxisMm);
        aligned = std::max(aligned, run.kneeCentreOffAlignedAxisMm);
        along = std::max(along, run.kneeAlongAxisMm);
        solved = std::max(solved, run.kneeSolvedOffAxisMm);
        mean = std::max(mean, run.meanMm);
      }
      std::printf("| %s | %s | %d/%d | %d | %s | %s | %s | %s | %s | flagged; centre <= 1 mm from the axis |\n",
                  noise == 0.0 ? "none" : (noise == 0.5 ? "0.5 mm" : "1 mm"),
                  rotationName<Rotation>(), flagged, runs, others, cell(off, 3).c_str(),
                  cell(aligned, 3).c_str(), cell(along, 1).c_str(), cell(solved, 3).c_str(),
                  cell(mean, 3).c_str());
    };
    hinge.template operator()<SvdRotation>();
    hinge.template operator()<TriangleRotation>();
  }

  // A 2 s gym.
  std::printf("\n### A 2 s gym (1 mm noise)\n\n");
  std::printf("| rotation | calibrated | joints flagged: in how many runs (warning) | mean mm, worst run | max mm, worst run | its joint |\n");
  std::printf("| --- | ---: | --- | ---: | ---: | --- |\n");
  auto short_gym = [&]<class Rotation>() {
    ActorOptions options;
    options.gymSeconds = 2.0;
    options.noiseMm = 1.0;
    int calibrated = 0;
    std::array<std::array<int, 5>, Body::jointCount> counts{};
    double mean = 0.0, max = 0.0;
    std::string_view worst_joint = "-";
    for (const GridPoint& p : points) {
      const kiip::synth::Actor actor(withPoint(options, p));
      const BodyRun run = runBody<double, Rotation>(actor);
      if (!run.status) continue;
      ++calibrated;
      for (std::size_t j = 0; j < Body::jointCount; ++j)
        ++counts[j][static_cast<std::size_t>(run.report.joints[j].warning)];
      mean = std::max(mean, run.meanMm);
      if (run.maxMm > max) {
        max = run.maxMm;
        worst_joint = Body::jointName(run.worst.joint);
      }
    }
    std::string flagged;
    for (std::size_t j = 0; j < Body::jointCount; ++j) {
      int n = 0;
      std::string kinds;
      for (std::size_t w = 1; w < 5; ++w) {
        if (counts[j][w] == 0) continue;
        n += counts[j][w];
        if (!kinds.empty()) kinds += ", ";
        kinds += warningName(static_cast<JointWarning>(w));
        if (counts[j][w] != n || kinds.find(',') != std::string::npos)
          kinds += " " + std::to_string(counts[j][w]);
      }
      if (n == 0) continue;
      if (!flagged.empty()) flagged += "; ";
      flagged += std::string(Body::jointName(j)) + ": " + std::to_string(n) + " (" + kinds + ")";
    }
    std::printf("| %s | %d/%zu | %s | %s | %s | %.*s |\n", rotationName<Rotation>(), calibrated,
                points.size(), flagged.empty() ? "none" : flagged.c_str(), cell(mean, 2).c_str(),
                cell(max, 2).c_str(), static_cast<int>(worst_joint.size()), worst_joint.data());
  };
  short_gym.template operator()<SvdRotation>();
  short_gym.template operator()<TriangleRotation>();
}


// ───────────────────────────── the harder actor (issue 12) ─────────────────────────────

using kiip::synth::Realism;
using Shown = kiip::synth::ShownTopology;

/// One actor's run through the shown-marker topology (a three-marker limb's never-seen
/// label dropped, as a host's marker set would), per joint.
struct HarderRun {
  bool ok = false;
  std::string failure;
  std::array<double, Body::jointCount> sumMm{};
  std::array<long, Body::jointCount> calculated{};
  long jointFrames = 0;
  double maxMm = 0.0;
  std::size_t maxJoint = 0;
  [[nodiscard]] double meanMm() const {
    double sum = 0.0;
    long n = 0;
    for (std::size_t j = 0; j < Body::jointCount; ++j) {
      sum += sumMm[j];
      n += calculated[j];
    }
    return n > 0 ? sum / static_cast<double>(n) : 0.0;
  }
};

/// --calibrate-trials: the harder actor's calibrations through calibrateTrials (the route of
/// `kiip calibrate`) instead of calibrate (that of `kiip solve --gym`).
bool calibrateWithTrials = false;

/// Calibrates on `actor`'s base pose (searched for) and gym, through the markers it shows;
/// false with `failure` set when that fails.
template <class Rotation>
bool calibrateOn(const kiip::synth::Actor& actor, kiip::Calibration<double, Shown>& calibration,
                 std::string& failure) {
  using Frame = kiip::MarkerFrame<double, Shown::markerCapacity>;
  kiip::MarkerFrame<double, Body::markerCount> full;
  std::vector<Frame> captured(actor.gymEnd());
  for (std::size_t k = 0; k < captured.size(); ++k) {
    actor.frame(k, full);
    kiip::synth::shownFrame(actor, full, captured[k]);
  }
  std::size_t base = captured.size();
  for (std::size_t k = 0; k < captured.size() && base == captured.size(); ++k)
    if (kiip::isBasePose(captured[k], calibration.topology.markerCount)) base = k;
  if (base != actor.basePoseFrame()) {
    failure = "base pose not found";
    return false;
  }
  const std::span<const Frame> gym(captured.data() + actor.gymBegin(),
                                   actor.gymEnd() - actor.gymBegin());
  kiip::CalibrationReport<Shown> report;
  // --calibrate-trials: the route of `kiip calibrate GYM`, calibrateTrials with the gym as
  // its one trial; otherwise that of `kiip solve --gym`.
  const std::array<kiip::CalibrationTrial<double, Shown::markerCapacity>, 1> trials{{{gym, "gym"}}};
  const kiip::Status s =
      calibrateWithTrials
          ? kiip::calibrateTrials<Rotation>(
                captured[base],
                std::span<const kiip::CalibrationTrial<double, Shown::markerCapacity>>(trials),
                calibration, report)
          : kiip::calibrate<Rotation>(captured[base], gym, calibration, report);
  if (!s) {
    failure = std::string(s.reason());
    return false;
  }
  return true;
}

/// Calibrates on `calibration_actor`, then solves `actor`'s performance (raw, or through the
/// causal filter; with or without the solver's joint-constrained refinement) against its
/// ground truth. The two actors differ at most in their noise: a noise-free twin gives the
/// perfect calibration of the same body, motion and artefact. Its typical fit residuals are
/// zero, though, and the solver sizes its outlier gates and weights by them, so they are taken
/// from a calibration on `actor` itself: what such a row isolates is the templates' and the
/// joint centres' error, not the solver's gates.
template <class Rotation>
HarderRun runHarder(const kiip::synth::Actor& actor, const kiip::synth::Actor& calibration_actor,
                    bool causal, bool refine, bool covariance) {
  using Frame = kiip::MarkerFrame<double, Shown::markerCapacity>;
  HarderRun run;
  const Shown topology = kiip::synth::shownTopology(actor);
  kiip::MarkerFrame<double, Body::markerCount> full;
  kiip::Calibration<double, Shown> calibration(topology);
  if (!calibrateOn<Rotation>(calibration_actor, calibration, run.failure)) return run;
  if (&calibration_actor != &actor) {
    kiip::Calibration<double, Shown> noisy(topology);
    if (!calibrateOn<Rotation>(actor, noisy, run.failure)) return run;
    calibration.typicalResidual = noisy.typicalResidual;
  }
  kiip::SolveOptions solve_options;
  solve_options.refineSkeleton = refine;
  solve_options.covarianceWeights = covariance;
  const kiip::ActorSolver<double, Shown, Rotation> solver(calibration, solve_options);
  kiip::filter::CausalFilter<double, Shown> filter({}, {}, topology);
  kiip::ActorPose<double, Shown> pose;
  Frame frame;
  for (std::size_t k = actor.performanceBegin(); k < actor.frameCount(); ++k) {
    actor.frame(k, full);
    kiip::synth::shownFrame(actor, full, frame);
    (void)solver.solve(frame, pose);
    if (causal) filter.apply(pose);
    const auto truth = actor.truth<double>(k);
    for (std::size_t j = 0; j < Body::jointCount; ++j) {
      ++run.jointFrames;
      if (pose.joints[j].quality != Quality::Calculated) continue;
      const double error = (pose.joints[j].position - truth.joints[j]).norm() * 1e3;
      run.sumMm[j] += error;
      ++run.calculated[j];
      if (error > run.maxMm) {
        run.maxMm = error;
        run.maxJoint = j;
      }
    }
  }
  run.ok = true;
  return run;
}

/// The information limit of `twin`'s performance (docs/accuracy.md, "The information limit
/// of one frame"): per joint-frame, the mean error the Cramér–Rao bound predicts for a solve of that
/// frame alone, from its noise-free twin's marker positions and the true joint centres, at
/// the actor's noise. Every 4th frame: the geometry changes slowly.
HarderRun runInformationLimit(const kiip::synth::Actor& twin, double noise_mm) {
  using Frame = kiip::MarkerFrame<double, Shown::markerCapacity>;
  HarderRun run;
  const Shown topology = kiip::synth::shownTopology(twin);
  kiip::MarkerFrame<double, Body::markerCount> full;
  Frame frame;
  std::array<kiip::Mat3d, Body::jointCount> covariance;
  for (std::size_t k = twin.performanceBegin(); k < twin.frameCount(); k += 4) {
    twin.frame(k, full);
    kiip::synth::shownFrame(twin, full, frame);
    const auto truth = twin.truth<double>(k);
    ++run.jointFrames;
    if (!kiip::analysis::jointCovarianceBound<Shown>(topology, frame, truth.joints,
                                                    noise_mm * 1e-3, covariance))
      continue;
    for (std::size_t j = 0; j < Body::jointCount; ++j) {
      const double expected = kiip::analysis::expectedDistance(covariance[j]) * 1e3;
      run.sumMm[j] += expected;
      ++run.calculated[j];
      if (expected > run.maxMm) {
        run.maxMm = expected;
        run.maxJoint = j;
      }
    }
  }
  run.jointFrames *= Body::jointCount;
  run.ok = true;
  return run;
}

/// One row of the harder actor's table: a realism, a calibration and a policy over the grid.
struct HarderAggregate {
  int runs = 0, failed = 0;
  double averageMean = 0.0, worstRunMean = 0.0, worstMax = 0.0;
  std::size_t worstMaxJoint = 0;
  std::array<double, Body::jointCount> sumMm{};
  std::array<long, Body::jointCount> calculated{};
  long jointFrames = 0;
  [[nodiscard]] double jointMean(std::size_t j) const {
    return calculated[j] > 0 ? sumMm[j] / static_cast<double>(calculated[j]) : 0.0;
  }
  [[nodiscard]] std::size_t worstJoint() const {
    std::size_t w = 0;
    for (std::size_t j = 1; j < Body::jointCount; ++j)
      if (jointMean(j) > jointMean(w)) w = j;
    return w;
  }
  /// The least-covered joint's share of its joint-frames that are calculated.
  [[nodiscard]] double coverage() const {
    if (jointFrames == 0) return 0.0;
    const double per_joint = static_cast<double>(jointFrames) / Body::jointCount;
    return static_cast<double>(*std::min_element(calculated.begin(), calculated.end())) / per_joint;
  }
};

struct HarderCase {
  const char* name;
  Realism realism;
  bool perfectCalibration = false;
  bool causal = false;
  bool refine = false;  ///< SolveOptions::refineSkeleton (kiip solve --refine)
  /// Section B's dropout row on top: 10 % dropout and six 0.3 s whole-limb occlusions.
  bool dropoutAndOcclusions = false;
  /// Not a solve: the information limit of the same actors (runInformationLimit).
  bool informationLimit = false;
  bool covariance = false;  ///< SolveOptions::covarianceWeights (kiip solve --covariance-weights)
};

constexpr std::array<double, 3> harder_heights{1.55, 1.75, 1.95};

template <class Rotation>
HarderAggregate harderSweep(const HarderCase& c, int seeds) {
  HarderAggregate a;
  for (const double height : harder_heights)
    for (int seed = 1; seed <= seeds; ++seed) {
      ActorOptions o;
      o.seed = static_cast<std::uint64_t>(seed);
      o.height = height;
      o.leadInSeconds = 0.5;
      o.noiseMm = 1.0;
      o.realism = c.realism;
      if (c.dropoutAndOcclusions) {
        o.dropout = 0.1;
        o.occlusions = 6;
      }
      const kiip::synth::Actor actor(o);
      ActorOptions clean = o;
      clean.noiseMm = 0.0;
      const kiip::synth::Actor twin(clean);
      const HarderRun run =
          c.informationLimit
              ? runInformationLimit(twin, o.noiseMm)
              : runHarder<Rotation>(actor, c.perfectCalibration ? twin : actor, c.causal, c.refine,
                                    c.covariance);
      ++a.runs;
      if (!run.ok) {
        ++a.failed;
        std::printf("| ^ %s, seed %d, %.2f m: %s | | | | | | | | |\n", c.name, seed, height,
                    run.failure.c_str());
        continue;
      }
      const double mean = run.meanMm();
      a.averageMean += mean;
      a.worstRunMean = std::max(a.worstRunMean, mean);
      if (run.maxMm > a.worstMax) {
        a.worstMax = run.maxMm;
        a.worstMaxJoint = run.maxJoint;
      }
      for (std::size_t j = 0; j < Body::jointCount; ++j) {
        a.sumMm[j] += run.sumMm[j];
        a.calculated[j] += run.calculated[j];
      }
      a.jointFrames += run.jointFrames;
    }
  if (a.runs > a.failed) a.averageMean /= a.runs - a.failed;
  return a;
}

/// `only`: print the rows whose name contains it (all when empty).
void printHarderTables(int seeds, std::string_view only_rows) {
  std::printf("### The harder actor (issue 12)\n\n");
  std::printf("Seeds 1-%d at heights 1.55, 1.75 and 1.95 m (%d actors per row), each with a 0.5 s\n"
              "lead-in (the base pose is searched for), a 20 s gym and errors over the 10 s\n"
              "performance at 120 Hz; 1 mm Gaussian marker noise per coordinate in every row.\n"
              "Calibrated (`kiip::calibrate`) and solved (`kiip::ActorSolver`) with the same\n"
              "rotation policy, on the markers the actor shows (`synth::shownTopology`: a\n"
              "three-marker limb's never-seen label dropped). \"calibration\": \"noisy\" calibrates\n"
              "on the noisy take itself; \"noise-free\" on its noise-free twin (same body, motion\n"
              "and artefact), which separates the calibration's share of the error from the\n"
              "per-frame solve's. \"mean\": over all calculated joint-frames of a run; \"worst\n"
              "joint\": the joint with the largest mean over every run's frames pooled; \"worst\n"
              "joint-frame\": the largest single error of any run. Issue 12's target on the\n"
              "harder actor: mean <= 1.15 mm, no joint above 1.6 mm mean, worst joint-frame <= 5 mm;\n"
              "with 10 %% dropout and six 0.3 s whole-limb occlusions (the dropout rows; the\n"
              "gym has the dropout too): every joint >= 99.5 %% calculated, worst joint-frame\n"
              "<= 8 mm, mean <= 1.5 mm. \"coverage\": the least-covered joint's share.\n\n",
              seeds, 3 * seeds);
  std::printf("| actor | rotation | calibration | filter | mean mm, average | mean mm, worst run | worst joint: its mean mm | worst joint-frame mm (joint) | coverage %%, worst joint | target met |\n");
  std::printf("| --- | --- | --- | --- | ---: | ---: | --- | --- | ---: | --- |\n");
  const Realism harder = Realism::harder();
  auto only = [&](auto change) {
    Realism r;
    change(r);
    return r;
  };
  Realism without_artefact = harder;
  without_artefact.artefactMm = 0.0;
  without_artefact.artefactDeg = 0.0;
  const std::vector<HarderCase> cases{
      {"generous (default actor)", Realism{}},
      {.name = "generous: information limit of one frame", .realism = Realism{}, .informationLimit = true},
      {"harder (Realism::harder())", harder},
      {.name = "harder: information limit of one frame", .realism = harder, .informationLimit = true},
      {"harder (Realism::harder())", harder, true},
      {"harder, causal filter", harder, false, true},
      {"harder + 10 % dropout + 6 x 0.3 s occlusions", harder, false, false, false, true},
      {"generous + 10 % dropout + 6 x 0.3 s occlusions", Realism{}, false, false, false, true},
      {"generous, refined (--refine)", Realism{}, false, false, true},
      {"harder, refined (--refine)", harder, false, false, true},
      {"harder, refined (--refine)", harder, true, false, true},
      {"harder, refined + causal filter", harder, false, true, true},
      {"gym range 1/3 only", only([](Realism& r) { r.gymRangeScale = 1.0 / 3.0; })},
      {"3-8 cm clusters on 15 mm stand-offs only", only([&](Realism& r) {
         r.clusterLimbs = harder.clusterLimbs;
         r.standoffMm = harder.standoffMm;
       })},
      {"3-marker forearms and shanks only", only([&](Realism& r) { r.threeMarkerLimbs = harder.threeMarkerLimbs; })},
      {"asymmetry 1.5-3 % only", only([&](Realism& r) { r.asymmetry = harder.asymmetry; })},
      {"clusters + 3 mm / 1 deg artefact", only([&](Realism& r) {
         r.clusterLimbs = harder.clusterLimbs;
         r.standoffMm = harder.standoffMm;
         r.artefactMm = harder.artefactMm;
         r.artefactDeg = harder.artefactDeg;
       })},
      {"harder at the full gym range", only([&](Realism& r) {
         r = harder;
         r.gymRangeScale = 1.0;
       })},
      {"harder without the artefact", without_artefact},
      {"harder without the artefact", without_artefact, true},
      {"harder without the artefact, refined (--refine)", without_artefact, false, false, true},
      {"harder without the artefact, refined (--refine)", without_artefact, true, false, true},
      {.name = "harder without the artefact: information limit of one frame",
       .realism = without_artefact, .informationLimit = true},
      {.name = "generous, covariance-weighted", .realism = Realism{}, .covariance = true},
      {.name = "harder, covariance-weighted", .realism = harder, .covariance = true},
      {.name = "harder, covariance-weighted", .realism = harder, .perfectCalibration = true, .covariance = true},
      {.name = "harder without the artefact, covariance-weighted", .realism = without_artefact, .covariance = true},
      {.name = "harder without the artefact, covariance-weighted", .realism = without_artefact,
       .perfectCalibration = true, .covariance = true},
      {.name = "harder + 10 % dropout + 6 x 0.3 s occlusions, covariance-weighted", .realism = harder,
       .dropoutAndOcclusions = true, .covariance = true},
      {.name = "generous + 10 % dropout + 6 x 0.3 s occlusions, covariance-weighted",
       .realism = Realism{}, .dropoutAndOcclusions = true, .covariance = true},
  };
  std::vector<std::pair<std::string, HarderAggregate>> details;
  for (const HarderCase& c : cases) {
    if (!only_rows.empty() && std::string_view(c.name).find(only_rows) == std::string_view::npos) continue;
    auto row = [&]<class Rotation>() {
      const HarderAggregate a = harderSweep<Rotation>(c, seeds);
      const std::size_t w = a.worstJoint();
      const std::string_view worst = Body::jointName(w);
      const std::string_view worst_frame = Body::jointName(a.worstMaxJoint);
      // Issue 12's targets: with dropout and occlusions every joint >= 99.5 % calculated,
      // worst joint-frame <= 8 mm, mean <= 1.5 mm; otherwise the raw 1 mm targets.
      const bool met = c.dropoutAndOcclusions
                           ? a.coverage() >= 0.995 && a.worstMax <= 8.0 && a.averageMean <= 1.5
                           : a.averageMean <= 1.15 && a.jointMean(w) <= 1.6 && a.worstMax <= 5.0;
      std::printf("| %s | %s | %s | %s | %s | %s | %.*s: %s | %s (%.*s) | %.2f | %s |\n", c.name,
                  c.informationLimit ? "any" : rotationName<Rotation>(),
                  c.informationLimit ? "true templates" : c.perfectCalibration ? "noise-free" : "noisy",
                  c.causal ? "causal" : "none", cell(a.averageMean, 3).c_str(),
                  cell(a.worstRunMean, 3).c_str(), static_cast<int>(worst.size()), worst.data(),
                  cell(a.jointMean(w), 3).c_str(), cell(a.worstMax, 2).c_str(),
                  static_cast<int>(worst_frame.size()), worst_frame.data(), a.coverage() * 100.0,
                  met ? "yes" : "**no**");
      if (c.realism.clusterLimbs == harder.clusterLimbs && c.realism.artefact() &&
          c.realism.asymmetry > 0.0 && !c.causal && !c.refine && !c.dropoutAndOcclusions)
        details.emplace_back(c.informationLimit
                                 ? std::string("information limit")
                                 : (c.realism.gymRangeScale == harder.gymRangeScale
                                        ? std::string()
                                        : std::string("full gym, ")) +
                                       rotationName<Rotation>() +
                                       (c.perfectCalibration ? ", noise-free calibration"
                                                             : ", noisy calibration"),
                             a);
    };
    row.template operator()<SvdRotation>();
    // The bound is the data's, not a policy's.
    if (!c.informationLimit) row.template operator()<TriangleRotation>();
  }
  if (details.empty()) return;
  std::printf("\nThe harder actor per joint: mean error in mm over every run's frames pooled\n"
              "(1 mm noise; the grid above).\n\n| joint |");
  for (const auto& d : details) std::printf(" %s |", d.first.c_str());
  std::printf("\n| --- |");
  for (std::size_t i = 0; i < details.size(); ++i) std::printf(" ---: |");
  std::printf("\n");
  for (std::size_t j = 0; j < Body::jointCount; ++j) {
    const std::string_view name = Body::jointName(j);
    std::printf("| %.*s |", static_cast<int>(name.size()), name.data());
    for (const auto& d : details) std::printf(" %s |", cell(d.second.jointMean(j), 3).c_str());
    std::printf("\n");
  }
  std::printf("\n");
}
}  // namespace

int main(int argc, char** argv) {
  int seeds = 5;
  bool harder_only = false;
  std::string_view only_rows;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (arg == "--harder") {
      harder_only = true;
    } else if (arg == "--calibrate-trials") {
      calibrateWithTrials = true;
    } else if (arg == "--rows" && i + 1 < argc) {
      only_rows = argv[++i];
    } else if (arg == "--help" || arg == "-h") {
      std::printf("usage: kiip_accuracy [--seeds N] [--harder [--rows TEXT] [--calibrate-trials]]\n"
                  "  Prints the accuracy tables of docs/accuracy.md: the arm-jig experiment and\n"
                  "  the full-body actor over N seeds (default 5) x heights 1.5, 1.75, 2.0 m,\n"
                  "  then the harder actor of issue 12 over N seeds x 1.55, 1.75, 1.95 m.\n"
                  "  --harder prints the harder actor's tables only; --rows TEXT only its rows\n"
                  "  whose name contains TEXT (e.g. --rows refined); --calibrate-trials\n"
                  "  calibrates them as `kiip calibrate GYM` does (calibrateTrials, one trial).\n");
      return 0;
    } else {
      std::fprintf(stderr, "kiip_accuracy: unknown argument '%s' (try --help)\n", argv[i]);
      return 2;
    }
  }
  if (seeds < 1 || seeds > 100) {
    std::fprintf(stderr, "kiip_accuracy: --seeds must be 1..100\n");
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  std::printf("# Kiip accuracy against ground truth\n\n");
  if (!harder_only) {
    printJigTables();
    printBodyTables(seeds);
    std::printf("\n");
  }
  printHarderTables(seeds, only_rows);
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  std::printf("\n(kiip_accuracy ran in %.1f s.)\n", elapsed.count());
  return 0;
}
