// SPDX-License-Identifier: MIT
// The C++ path from a real capture file to joint centres, in one page:
//   1. read a C3D (any processor format) into trajectories in the file's units and axes;
//   2. map a marker set onto your own topology (a pelvis and two 5-marker thigh clusters);
//   3. calibrate the hips from a functional trial (calibrateTrials: centres, uncertainty);
//   4. solve another take of the same subject frame by frame;
//   5. write the joint centres as CSV in the take's units and axes.
// Every kiip::Error (a missing file, a label the file lacks, unknown units) is caught and
// printed as one line. It includes only the headers it needs, so it builds in seconds.
//
//   kiip_real_capture FunctionalLHip.c3d FunctionalWalk.c3d joints.csv
//   (btkdata/others/ in the test data; see README.md next to this file)
#include <kiip/calibration/trials.hpp>
#include <kiip/io/c3d.hpp>
#include <kiip/io/frames.hpp>
#include <kiip/io/marker_set.hpp>
#include <kiip/rotation/svd.hpp>
#include <kiip/solve/solver.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

// Your skeleton: limbs with their marker counts, joints between them. A compile-time
// topology is checked by the compiler (names, counts, one root, no cycles).
struct Hips {
  static constexpr std::array limbs{kiip::LimbSpec{"pelvis", 4}, kiip::LimbSpec{"thigh_l", 5},
                                    kiip::LimbSpec{"thigh_r", 5}};
  static constexpr std::array joints{kiip::JointSpec{"hip_l", "pelvis", "thigh_l"},
                                     kiip::JointSpec{"hip_r", "pelvis", "thigh_r"}};
};
using Traits = kiip::TopologyTraits<Hips>;
using Frame = kiip::MarkerFrame<double, Traits::markerCount>;

// The file's labels on each limb, in the topology's limb order (a marker-set file says the
// same: `pelvis: LASI RASI LPSI RPSI`, read with kiip::io::readMarkerSet<Hips>).
kiip::io::MarkerSet<Hips> markerSet() {
  kiip::io::MarkerSet<Hips> set;
  set.labels = {std::vector<std::string>{"LASI", "RASI", "LPSI", "RPSI"},
                {"LF01", "LF02", "LF03", "LF04", "LF05"},
                {"RF01", "RF02", "RF03", "RF04", "RF05"}};
  set.source = "the example's marker set";
  return set;
}

struct Loaded {
  kiip::io::C3dFile file;
  kiip::io::FileCoordinates coords;  // the file's axes and units, for converting back
  std::vector<Frame> frames;         // Kiip's frame: metres, y-up
};

Loaded load(const std::string& path) {
  Loaded take{kiip::io::readC3d(path), {}, {}};
  // Which file column feeds each marker slot; fails naming every label the file lacks.
  const std::vector<int> columns = kiip::io::mapMarkers(markerSet(), take.file.trajectories.labels);
  // C3D axes from POINT:Y_SCREEN (z-up when absent), units from POINT:UNITS.
  take.coords = kiip::io::fileCoordinates(take.file.trajectories,
                                          kiip::io::c3dAxisMapping(take.file.info));
  take.frames = kiip::io::markerFrames<double, Traits::markerCount>(take.file.trajectories,
                                                                    columns, take.coords);
  return take;
}

int run(const std::string& trial_path, const std::string& take_path, const std::string& out_path) {
  const Loaded trial = load(trial_path);
  const Loaded take = load(take_path);

  // The base pose: a frame with every marker visible; it defines the templates' frame.
  std::size_t base = 0;
  while (base < trial.frames.size() && !kiip::isBasePose(trial.frames[base])) ++base;
  if (base == trial.frames.size()) {
    std::fprintf(stderr, "error: %s has no frame with every marker of the set\n", trial_path.c_str());
    return 1;
  }
  // Calibration trials: whole files or ranges (span.subspan) of them, any number.
  const std::vector<kiip::CalibrationTrial<double, Traits::markerCount>> trials{
      {std::span<const Frame>(trial.frames), "functional trial"}};
  kiip::Calibration<double, Hips> calibration;
  kiip::CalibrationReport<Hips> report;
  const kiip::Status status = kiip::calibrateTrials<kiip::SvdRotation>(
      trial.frames[base], std::span<const kiip::CalibrationTrial<double, Traits::markerCount>>(trials),
      calibration, report);
  if (!status) {
    std::fprintf(stderr, "error: calibration: %s\n", std::string(status.reason()).c_str());
    return 1;
  }
  // Per joint: frames, rank, hinge, uncertainty (mm), range of motion, and warnings.
  std::printf("%s", kiip::formatTrialsReport(report, trials).c_str());

  // Solve every frame of the other take (the frame path: no allocation).
  const kiip::ActorSolver<double, Hips, kiip::SvdRotation> solver(calibration);
  kiip::ActorPose<double, Hips> pose;
  std::FILE* out = std::fopen(out_path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "error: cannot write %s\n", out_path.c_str());
    return 1;
  }
  std::fprintf(out, "time,hip_l_x,hip_l_y,hip_l_z,hip_r_x,hip_r_y,hip_r_z\n");
  std::size_t solved = 0;
  for (const Frame& frame : take.frames) {
    (void)solver.solve(frame, pose);
    std::fprintf(out, "%.4f", frame.time);
    for (const auto& joint : pose.joints) {
      if (joint.quality != kiip::Quality::Calculated) {
        std::fprintf(out, ",,,");  // not solved this frame (occluded, or uncalibrated)
        continue;
      }
      // Back into the take's own axes and units (millimetres for these files).
      const kiip::Vec3d p = take.coords.toFile(joint.position);
      std::fprintf(out, ",%.3f,%.3f,%.3f", p.x(), p.y(), p.z());
    }
    std::fprintf(out, "\n");
    solved += pose.joints[0].quality == kiip::Quality::Calculated ? 1U : 0U;
  }
  std::fclose(out);
  std::printf("solved %zu of %zu frames of %s; joint centres written to %s (%s)\n", solved,
              take.frames.size(), take_path.c_str(), out_path.c_str(),
              take.file.trajectories.units.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: kiip_real_capture TRIAL.c3d TAKE.c3d OUT.csv\n");
    return 2;
  }
  std::error_code ec;
  if (!std::filesystem::exists(argv[1], ec)) {
    std::printf("skipped: %s is absent\n", argv[1]);
    return 77;
  }
  try {
    return run(argv[1], argv[2], argv[3]);
  } catch (const kiip::Error& e) {  // every set-up error of Kiip: one clear line
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
