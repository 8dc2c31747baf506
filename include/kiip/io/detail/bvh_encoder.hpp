// SPDX-License-Identifier: MIT
// The BVH writer's machinery behind kiip::io::encodeBvh: the checks of the BvhFile
// invariant, the per-joint plan (which channels are written, in what order), the hierarchy
// text, and the motion table written number by number with std::to_chars into one line
// buffer (no stream, no allocation per number or per frame).
#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/io/bvh/file.hpp"
#include "kiip/io/bvh/kinematics.hpp"
#include "kiip/io/bvh/names.hpp"
#include "kiip/io/detail/text_parse.hpp"

namespace kiip::io::detail {

/// The joint's rotation channels as an order, when they are exactly one per axis.
inline bool bvhPlainOrder(const BvhJoint& joint, BvhRotationOrder& order,
                          std::array<std::size_t, 3>& index) noexcept {
  std::array<int, 3> axes{};
  std::size_t n = 0;
  for (std::size_t c = 0; c < joint.channels.size(); ++c)
    if (isBvhRotation(joint.channels[c])) {
      if (n == 3) return false;
      axes[n] = bvhAxis(joint.channels[c]);
      index[n++] = c;
    }
  if (n != 3) return false;
  for (int o = 0; o < 6; ++o)
    if (bvhOrderAxes(static_cast<BvhRotationOrder>(o)) == axes) {
      order = static_cast<BvhRotationOrder>(o);
      return true;
    }
  return false;
}

/// kiip::fail with the first thing encodeBvh cannot write: a broken invariant, a name that
/// is not isValidBvhName or not unique, a non-finite offset, value or frame time.
inline void checkBvhForWriting(const BvhFile& file) {
  const std::size_t joint_count = file.joints.size();
  if (joint_count == 0) fail("encodeBvh: the file has no joints");
  const std::size_t channels = file.channelCount();
  if (file.values.size() != file.frames * channels)
    failWith("encodeBvh: ", file.values.size(), " values for ", file.frames, " frames of ",
             channels, " channels");
  if (!std::isfinite(file.frameTime) || file.frameTime < 0.0)
    fail("encodeBvh: the frame time must be finite and >= 0");
  for (std::size_t j = 0; j < joint_count; ++j) {
    const BvhJoint& joint = file.joints[j];
    if (!isValidBvhName(joint.name))
      failWith("encodeBvh: joint name ", detail::quoted(joint.name),
               " must be letters, digits, '_' or '-' (see sanitizeBvhNames)");
    if (j == 0 ? joint.parent != -1
               : (joint.parent < 0 || static_cast<std::size_t>(joint.parent) >= j))
      failWith("encodeBvh: joint '", joint.name,
               j == 0 ? "' is first and must be the root (parent -1)"
                      : "' must have a parent listed before it");
    if (!joint.offset.allFinite() || !joint.endOffset.allFinite())
      failWith("encodeBvh: joint '", joint.name, "' has a non-finite offset");
  }
  std::vector<std::string_view> names;
  names.reserve(joint_count);
  for (const BvhJoint& joint : file.joints) names.emplace_back(joint.name);
  std::sort(names.begin(), names.end());
  const auto twin = std::adjacent_find(names.begin(), names.end());
  if (twin != names.end()) failWith("encodeBvh: two joints are named '", *twin, '\'');
  for (std::size_t v = 0; v < file.values.size(); ++v)
    if (!std::isfinite(file.values[v]))
      failWith("encodeBvh: frame ", v / channels, ", channel ", v % channels, " is not finite");
}

/// What encodeBvh writes for every joint, and in which order.
class BvhEncoder {
 public:
  /// \pre checkBvhForWriting(file) passed.
  explicit BvhEncoder(const BvhFile& file) : file_(file), plans_(file.joints.size()) {
    const std::size_t joint_count = file.joints.size();
    children_.resize(joint_count);
    for (std::size_t j = 1; j < joint_count; ++j)
      children_[static_cast<std::size_t>(file.joints[j].parent)].push_back(j);
    double bone_length = 0.0;
    std::size_t bones = 0;
    for (const BvhJoint& joint : file.joints)
      if (joint.parent >= 0 && joint.offset.norm() > 0.0) {
        bone_length += joint.offset.norm();
        ++bones;
      }
    bone_length_ = bones > 0 ? bone_length / static_cast<double>(bones) : 1.0;
    const std::vector<std::size_t> first = file.channelOffsets();
    for (std::size_t j = 0; j < joint_count; ++j) {
      const BvhJoint& joint = file.joints[j];
      Plan& plan = plans_[j];
      plan.firstChannel = first[j];
      plan.positions = j == 0;
      for (BvhChannel c : joint.channels) plan.positions = plan.positions || !isBvhRotation(c);
      plan.plain = bvhPlainOrder(joint, plan.order, plan.rotationIndex);
      if (!plan.plain) plan.order = BvhRotationOrder::ZXY;
    }
  }

  std::string encode() {
    const std::size_t joint_count = file_.joints.size();
    const std::size_t channels = file_.channelCount();
    std::string out;
    out.reserve(64 * joint_count + file_.frames * (channels + 3 * joint_count) * 12 + 64);
    out += "HIERARCHY\n";
    hierarchy(out);
    out += "MOTION\nFrames: ";
    appendNumber(out, file_.frames);
    out += "\nFrame Time: ";
    appendNumber(out, file_.frameTime);
    out += '\n';
    motion(out);
    return out;
  }

 private:
  struct Plan {
    std::size_t firstChannel = 0;
    bool positions = false;
    bool plain = false;  ///< rotation channels copied as they are
    BvhRotationOrder order = BvhRotationOrder::ZXY;
    std::array<std::size_t, 3> rotationIndex{};
  };
  /// The longest shortest-round-trip double ("-2.2250738585072014e-308") plus a blank.
  static constexpr std::size_t kNumberBytes = 32;

  // Indentation is capped so that a pathologically deep chain cannot make the output
  // quadratic in the joint count; it is cosmetic to every reader.
  static void indent(std::string& out, std::size_t depth) {
    out.append(std::min<std::size_t>(depth, 32), '\t');
  }
  static void vector(std::string& out, const Vec3d& v) {
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      appendNumber(out, v[a] == 0.0 ? 0.0 : v[a]);  // no "-0" in the hierarchy
    }
  }

  void jointHeader(std::string& out, std::size_t j, std::size_t depth) {
    const BvhJoint& joint = file_.joints[j];
    const Plan& plan = plans_[j];
    indent(out, depth);
    out += j == 0 ? "ROOT " : "JOINT ";
    out += joint.name;
    out += '\n';
    indent(out, depth);
    out += "{\n";
    indent(out, depth + 1);
    out += "OFFSET";
    vector(out, j == 0 ? Vec3d::Zero() : joint.offset);
    out += '\n';
    indent(out, depth + 1);
    out += plan.positions ? "CHANNELS 6 Xposition Yposition Zposition" : "CHANNELS 3";
    for (int axis : bvhOrderAxes(plan.order)) {
      out += ' ';
      out += bvhChannelName(static_cast<BvhChannel>(3 + axis));
    }
    out += '\n';
    order_.push_back(j);
  }

  /// Depth first, children in index order, on an explicit stack (any depth).
  void hierarchy(std::string& out) {
    struct Item {
      std::size_t joint;
      std::size_t nextChild;
    };
    std::vector<Item> stack{{0, 0}};
    order_.reserve(file_.joints.size());
    jointHeader(out, 0, 0);
    while (!stack.empty()) {
      Item& top = stack.back();
      const std::size_t depth = stack.size();
      if (top.nextChild < children_[top.joint].size()) {
        const std::size_t child = children_[top.joint][top.nextChild++];
        jointHeader(out, child, depth);
        stack.push_back({child, 0});
        continue;
      }
      const BvhJoint& joint = file_.joints[top.joint];
      if (joint.endSite || children_[top.joint].empty()) {
        Vec3d end = joint.endOffset;
        if (!joint.endSite)
          end = joint.offset.norm() > 0.0 ? joint.offset : Vec3d(0.0, bone_length_, 0.0);
        indent(out, depth);
        out += "End Site\n";
        indent(out, depth);
        out += "{\n";
        indent(out, depth + 1);
        out += "OFFSET";
        vector(out, end);
        out += '\n';
        indent(out, depth);
        out += "}\n";
      }
      indent(out, depth - 1);
      out += "}\n";
      stack.pop_back();
    }
  }

  static char* put(char* at, double v) noexcept {
    *at++ = ' ';
    return std::to_chars(at, at + (kNumberBytes - 1), v).ptr;
  }

  /// Every frame into one reused line buffer, then appended: no allocation per frame.
  void motion(std::string& out) {
    std::size_t numbers = 0;
    for (const Plan& plan : plans_) numbers += plan.positions ? 6 : 3;
    std::string line(numbers * kNumberBytes + 1, '\0');
    std::vector<Vec3d> previous(file_.joints.size(), Vec3d::Zero());
    const std::size_t channels = file_.channelCount();
    for (std::size_t f = 0; f < file_.frames; ++f) {
      const double* values = file_.values.data() + f * channels;
      char* at = line.data();
      for (std::size_t j : order_) {
        const BvhJoint& joint = file_.joints[j];
        const Plan& plan = plans_[j];
        const double* own = values + plan.firstChannel;
        if (plan.positions) {
          Vec3d p = j == 0 ? joint.offset : Vec3d::Zero();
          for (std::size_t c = 0; c < joint.channels.size(); ++c)
            if (!isBvhRotation(joint.channels[c])) p[bvhAxis(joint.channels[c])] += own[c];
          for (int a = 0; a < 3; ++a) at = put(at, p[a]);
        }
        if (plan.plain) {
          for (std::size_t index : plan.rotationIndex) at = put(at, own[index]);
        } else {
          const Mat3d r = bvhChannelRotation(joint, own);
          const Vec3d angles = bvhEulerAngles(r, plan.order, f > 0 ? &previous[j] : nullptr);
          previous[j] = angles;
          for (int a = 0; a < 3; ++a) at = put(at, angles[a]);
        }
      }
      *at++ = '\n';
      // Every number was written after a blank; the line's first blank is dropped.
      out.append(line.data() + 1, static_cast<std::size_t>(at - line.data() - 1));
    }
  }

  const BvhFile& file_;
  std::vector<Plan> plans_;
  std::vector<std::vector<std::size_t>> children_;
  std::vector<std::size_t> order_;  ///< joints in the order written
  double bone_length_ = 1.0;        ///< average bone, for End Sites the file lacks
};

}  // namespace kiip::io::detail
