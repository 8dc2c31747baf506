// SPDX-License-Identifier: MIT
// BVH writing (io/bvh/write.hpp): encodeBvh, which writes every number with std::to_chars
// into one reused line buffer, beside the encoder it replaced (same output, every number
// appended to the std::string through its own small buffer; kept verbatim below) and a
// straightforward std::ostringstream writer (precision 17, not byte-identical). Inputs: a
// solved actor as ActorBvhWriter makes it (22 joints, plain ZXY rotations, 120 Hz) and a
// file whose channel layouts force the Euler re-expression path.
#include <benchmark/benchmark.h>

#include <kiip/io/bvh.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <iomanip>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace {

using kiip::io::BvhChannel;
using kiip::io::BvhFile;
using kiip::io::BvhJoint;

/// A solved actor's shape: a root with 6 channels, 21 joints with 3 (ZXY), smooth random
/// rotations of up to 60 degrees and a walking root, `frames` frames at 120 Hz.
BvhFile actorTake(std::size_t frames) {
  kiip::io::BvhBuilder builder(1.0 / 120.0);
  const std::array<int, 22> parents = {-1, 0, 1, 2, 3, 4, 3, 6, 7, 8, 3, 10, 11, 12,
                                       0, 14, 15, 16, 0, 18, 19, 20};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t j = 0; j < parents.size(); ++j)
    builder.addJoint("joint_" + std::to_string(j), parents[j],
                     j == 0 ? kiip::Vec3d(0, 950, 0) : kiip::Vec3d(40 * u(rng), 200 + 60 * u(rng), 20 * u(rng)));
  std::vector<std::array<double, 6>> phase(parents.size());
  for (auto& p : phase)
    for (double& x : p) x = 6.28 * u(rng);
  std::vector<Eigen::Quaterniond> rotations(parents.size());
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / 120.0;
    for (std::size_t j = 0; j < parents.size(); ++j) {
      const auto& p = phase[j];
      const Eigen::Vector3d axis(std::sin(p[0] + t), std::cos(p[1] + 0.7 * t), std::sin(p[2] + 1.3 * t));
      rotations[j] = Eigen::Quaterniond(Eigen::AngleAxisd(1.05 * std::sin(p[3] + 2.0 * t), axis.normalized()));
    }
    builder.addFrame(kiip::Vec3d(1400.0 * t, 20.0 * std::sin(12.0 * t), 30.0 * std::cos(6.0 * t)), rotations);
  }
  return builder.take();
}

/// Channel layouts the writer must re-express in ZXY (two rotations, repeated axes, a joint
/// without rotations) and position channels on non-root joints.
BvhFile oddTake(std::size_t frames) {
  BvhFile f;
  f.frameTime = 1.0 / 120.0;
  auto joint = [&f](const char* name, int parent, kiip::Vec3d offset, std::vector<BvhChannel> channels) {
    BvhJoint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = std::move(channels);
    f.joints.push_back(std::move(j));
  };
  using C = BvhChannel;
  joint("Hips", -1, {1.5, 0, 90.25}, {C::Xrotation, C::Xposition, C::Zrotation, C::Yposition});
  joint("Spine", 0, {0, 10, 0}, {C::Yrotation, C::Xrotation});
  joint("Leg", 0, {0, -10, 0}, {C::Zrotation, C::Zrotation, C::Xrotation, C::Zposition});
  joint("Arm", 1, {3, 10, -4}, {C::Yrotation, C::Xrotation, C::Zrotation});
  joint("Bare", 3, {0, 0, 0}, {});
  f.frames = frames;
  const std::size_t n = f.channelCount();
  for (std::size_t k = 0; k < frames; ++k)
    for (std::size_t c = 0; c < n; ++c)
      f.values.push_back(std::sin(0.01 * static_cast<double>(k * (c + 1))) * 200.0);
  return f;
}

/// The encoder encodeBvh replaced, verbatim (but for its name and the using-declarations):
/// every number through detail::appendNumber, i.e. std::to_chars into a small buffer and
/// then std::string::append, one item per call.
std::string previousEncodeBvh(const BvhFile& file) {
  using kiip::io::detail::appendNumber;
  namespace detail = kiip::io::detail;
  using namespace kiip::io;
  using kiip::Vec3d;
  using kiip::Mat3d;
  using kiip::fail;
  const std::size_t joint_count = file.joints.size();
  if (joint_count == 0) fail("encodeBvh: the file has no joints");
  const std::size_t channels = file.channelCount();
  if (file.values.size() != file.frames * channels)
    fail(("encodeBvh: " + std::to_string(file.values.size()) + " values for " +
          std::to_string(file.frames) + " frames of " + std::to_string(channels) + " channels")
             .c_str());
  if (!std::isfinite(file.frameTime) || file.frameTime < 0.0)
    fail("encodeBvh: the frame time must be finite and >= 0");
  for (std::size_t j = 0; j < joint_count; ++j) {
    const BvhJoint& joint = file.joints[j];
    if (!isValidBvhName(joint.name))
      fail(("encodeBvh: joint name " + detail::quoted(joint.name) +
            " must be letters, digits, '_' or '-' (see sanitizeBvhNames)")
               .c_str());
    if (j == 0 ? joint.parent != -1 : (joint.parent < 0 || static_cast<std::size_t>(joint.parent) >= j))
      fail(("encodeBvh: joint '" + joint.name +
            (j == 0 ? "' is first and must be the root (parent -1)"
                    : "' must have a parent listed before it"))
               .c_str());
    if (!joint.offset.allFinite() || !joint.endOffset.allFinite())
      fail(("encodeBvh: joint '" + joint.name + "' has a non-finite offset").c_str());
  }
  {
    std::vector<std::string_view> names;
    names.reserve(joint_count);
    for (const BvhJoint& joint : file.joints) names.emplace_back(joint.name);
    std::sort(names.begin(), names.end());
    const auto twin = std::adjacent_find(names.begin(), names.end());
    if (twin != names.end())
      fail(("encodeBvh: two joints are named '" + std::string(*twin) + "'").c_str());
  }
  for (std::size_t v = 0; v < file.values.size(); ++v)
    if (!std::isfinite(file.values[v]))
      fail(("encodeBvh: frame " + std::to_string(v / channels) + ", channel " +
            std::to_string(v % channels) + " is not finite")
               .c_str());

  // Depth-first order, children in index order.
  std::vector<std::vector<std::size_t>> children(joint_count);
  for (std::size_t j = 1; j < joint_count; ++j)
    children[static_cast<std::size_t>(file.joints[j].parent)].push_back(j);
  double bone_length = 0.0;
  std::size_t bones = 0;
  for (const BvhJoint& joint : file.joints)
    if (joint.parent >= 0 && joint.offset.norm() > 0.0) {
      bone_length += joint.offset.norm();
      ++bones;
    }
  bone_length = bones > 0 ? bone_length / static_cast<double>(bones) : 1.0;

  // Per joint: what gets written.
  struct Plan {
    bool positions = false;
    bool plain = false;  // rotation channels copied as they are
    BvhRotationOrder order = BvhRotationOrder::ZXY;
    std::array<std::size_t, 3> rotation_index{};
  };
  std::vector<Plan> plans(joint_count);
  for (std::size_t j = 0; j < joint_count; ++j) {
    const BvhJoint& joint = file.joints[j];
    Plan& plan = plans[j];
    plan.positions = j == 0;
    for (BvhChannel c : joint.channels) plan.positions = plan.positions || !isBvhRotation(c);
    plan.plain = detail::bvhPlainOrder(joint, plan.order, plan.rotation_index);
    if (!plan.plain) plan.order = BvhRotationOrder::ZXY;
  }

  std::string out;
  out.reserve(64 * joint_count + file.frames * (channels + 3 * joint_count) * 12 + 64);
  out += "HIERARCHY\n";
  struct Item {
    std::size_t joint;
    std::size_t next_child;
  };
  std::vector<Item> stack{{0, 0}};
  std::vector<std::size_t> order;  // joints in the order written
  // Indentation is capped so that a pathologically deep chain cannot make the output
  // quadratic in the joint count; it is cosmetic to every reader.
  auto indent = [&](std::size_t depth) { out.append(std::min<std::size_t>(depth, 32), '\t'); };
  auto vec = [&](const Vec3d& v) {
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      appendNumber(out, v[a] == 0.0 ? 0.0 : v[a]);  // no "-0" in the hierarchy
    }
  };
  auto header = [&](std::size_t j, std::size_t depth) {
    const BvhJoint& joint = file.joints[j];
    const Plan& plan = plans[j];
    indent(depth);
    out += j == 0 ? "ROOT " : "JOINT ";
    out += joint.name;
    out += '\n';
    indent(depth);
    out += "{\n";
    indent(depth + 1);
    out += "OFFSET";
    vec(j == 0 ? Vec3d::Zero() : joint.offset);
    out += '\n';
    indent(depth + 1);
    out += plan.positions ? "CHANNELS 6 Xposition Yposition Zposition" : "CHANNELS 3";
    for (int axis : bvhOrderAxes(plan.order)) {
      out += ' ';
      out += bvhChannelName(static_cast<BvhChannel>(3 + axis));
    }
    out += '\n';
    order.push_back(j);
  };
  header(0, 0);
  while (!stack.empty()) {
    Item& top = stack.back();
    const std::size_t depth = stack.size();
    if (top.next_child < children[top.joint].size()) {
      const std::size_t child = children[top.joint][top.next_child++];
      header(child, depth);
      stack.push_back({child, 0});
      continue;
    }
    const BvhJoint& joint = file.joints[top.joint];
    if (joint.endSite || children[top.joint].empty()) {
      Vec3d end = joint.endOffset;
      if (!joint.endSite) {
        end = joint.offset.norm() > 0.0 ? joint.offset : Vec3d(0.0, bone_length, 0.0);
      }
      indent(depth);
      out += "End Site\n";
      indent(depth);
      out += "{\n";
      indent(depth + 1);
      out += "OFFSET";
      vec(end);
      out += '\n';
      indent(depth);
      out += "}\n";
    }
    indent(depth - 1);
    out += "}\n";
    stack.pop_back();
  }

  out += "MOTION\nFrames: ";
  appendNumber(out, file.frames);
  out += "\nFrame Time: ";
  appendNumber(out, file.frameTime);
  out += '\n';
  const std::vector<std::size_t> first = file.channelOffsets();
  std::vector<Vec3d> previous(joint_count, Vec3d::Zero());
  for (std::size_t f = 0; f < file.frames; ++f) {
    const double* values = file.values.data() + f * channels;
    bool first_value = true;
    auto put = [&](double v) {
      if (!first_value) out += ' ';
      first_value = false;
      appendNumber(out, v);
    };
    for (std::size_t j : order) {
      const BvhJoint& joint = file.joints[j];
      const Plan& plan = plans[j];
      const double* own = values + first[j];
      if (plan.positions) {
        Vec3d p = j == 0 ? joint.offset : Vec3d::Zero();
        for (std::size_t c = 0; c < joint.channels.size(); ++c)
          if (!isBvhRotation(joint.channels[c])) p[bvhAxis(joint.channels[c])] += own[c];
        for (int a = 0; a < 3; ++a) put(p[a]);
      }
      if (plan.plain) {
        for (std::size_t index : plan.rotation_index) put(own[index]);
      } else {
        const Mat3d r = detail::bvhChannelRotation(joint, own);
        const Vec3d angles = bvhEulerAngles(r, plan.order, f > 0 ? &previous[j] : nullptr);
        previous[j] = angles;
        for (int a = 0; a < 3; ++a) put(angles[a]);
      }
    }
    out += '\n';
  }
  return out;
}

/// What a first implementation would write: an ostringstream, precision 17, the same
/// hierarchy rules for plain files (the benchmark feeds it the actor take only).
std::string streamEncodeBvh(const BvhFile& file) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "HIERARCHY\n";
  std::vector<std::vector<std::size_t>> children(file.joints.size());
  for (std::size_t j = 1; j < file.joints.size(); ++j)
    children[static_cast<std::size_t>(file.joints[j].parent)].push_back(j);
  auto write = [&](auto& self, std::size_t j, std::size_t depth) -> void {
    const BvhJoint& joint = file.joints[j];
    const std::string tabs(depth, '\t');
    out << tabs << (j == 0 ? "ROOT " : "JOINT ") << joint.name << "\n" << tabs << "{\n";
    out << tabs << "\tOFFSET " << joint.offset.x() << ' ' << joint.offset.y() << ' '
        << joint.offset.z() << "\n";
    out << tabs << "\tCHANNELS " << joint.channels.size();
    for (BvhChannel c : joint.channels) out << ' ' << kiip::io::bvhChannelName(c);
    out << "\n";
    for (std::size_t child : children[j]) self(self, child, depth + 1);
    if (children[j].empty())
      out << tabs << "\tEnd Site\n" << tabs << "\t{\n" << tabs << "\t\tOFFSET 0 1 0\n"
          << tabs << "\t}\n";
    out << tabs << "}\n";
  };
  write(write, 0, 0);
  out << "MOTION\nFrames: " << file.frames << "\nFrame Time: " << file.frameTime << "\n";
  const std::size_t channels = file.channelCount();
  for (std::size_t f = 0; f < file.frames; ++f) {
    for (std::size_t c = 0; c < channels; ++c) {
      if (c > 0) out << ' ';
      out << file.values[f * channels + c];
    }
    out << '\n';
  }
  return out.str();
}

template <class Encode>
void run(benchmark::State& state, const BvhFile& file, Encode encode) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string text = encode(file);
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.SetItemsProcessed(static_cast<long long>(state.iterations() * file.values.size()));
  state.SetBytesProcessed(static_cast<long long>(state.iterations() * bytes));
}

const BvhFile& actor() {
  static const BvhFile file = actorTake(1200);
  return file;
}
const BvhFile& odd() {
  static const BvhFile file = oddTake(20000);
  return file;
}

void BM_EncodeBvh_Actor(benchmark::State& state) { run(state, actor(), kiip::io::encodeBvh); }
void BM_PreviousEncodeBvh_Actor(benchmark::State& state) { run(state, actor(), previousEncodeBvh); }
void BM_StreamEncodeBvh_Actor(benchmark::State& state) { run(state, actor(), streamEncodeBvh); }
void BM_EncodeBvh_EulerPath(benchmark::State& state) { run(state, odd(), kiip::io::encodeBvh); }
void BM_PreviousEncodeBvh_EulerPath(benchmark::State& state) { run(state, odd(), previousEncodeBvh); }

/// The new and the previous encoder write the same bytes; the benchmark refuses to run otherwise.
bool sameOutput() {
  return kiip::io::encodeBvh(actor()) == previousEncodeBvh(actor()) &&
         kiip::io::encodeBvh(odd()) == previousEncodeBvh(odd());
}

}  // namespace

BENCHMARK(BM_EncodeBvh_Actor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PreviousEncodeBvh_Actor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StreamEncodeBvh_Actor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodeBvh_EulerPath)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PreviousEncodeBvh_EulerPath)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  if (!sameOutput()) {
    std::fputs("bench_bvh: encodeBvh and the previous encoder disagree\n", stderr);
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
