// SPDX-License-Identifier: MIT
// RuntimeTopology: a skeleton whose limbs and joints are given at run time (read from a
// marker-set file), held in arrays whose capacities are fixed at compile time, so that the
// pipeline's frame path stays fixed-size. It offers TopologyTraits' tables and look-ups
// under the same names, as values of an object instead of constants of a type.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "kiip/config.hpp"
#include "kiip/core/status.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip {

/// Which item of a topology a failed check is about (index into the limbs or joints given;
/// -1: none), so that a file parser can name the line it came from.
struct TopologyCheck {
  Status status;
  int limb = -1;
  int joint = -1;
};

/// A topology built at run time, with room for `MaxLimbs` limbs (and so MaxLimbs - 1
/// joints), `MaxMarkers` markers in all and `MaxLimbMarkers` markers on any one limb.
/// Use it as `Kiip<UseTopology<RuntimeTopology<32, 128>>>`; build it with make() (Status),
/// from() (kiip::Error) or of<FullBody>() (a compile-time topology loaded at run time).
///
/// Its members carry TopologyTraits' names (limbCount, limbMarkers, jointParent,
/// jointOrder, findLimb, ...), so code written against a topology object works with both;
/// arrays are sized by the capacities and used up to limbCount, jointCount, markerCount.
/// Class invariant (after make()): the same as validateTopology's, and every count within
/// its capacity. The members are public for that uniform access; treat them as read-only.
/// A plain value: copying it never allocates; names are stored inside it.
template <std::size_t MaxLimbs, std::size_t MaxMarkers, int MaxLimbMarkers = 8>
class RuntimeTopology {
  static_assert(MaxLimbs >= 1 && MaxMarkers >= 3 && MaxLimbMarkers >= 3,
                "kiip: RuntimeTopology needs room for at least one limb of three markers");

 public:
  static constexpr bool isRuntime = true;
  static constexpr std::size_t limbCapacity = MaxLimbs;
  static constexpr std::size_t jointCapacity = MaxLimbs - 1;
  static constexpr std::size_t markerCapacity = MaxMarkers;
  static constexpr int limbMarkerCapacity = MaxLimbMarkers;
  /// The most joints one limb may touch (its proximal and distal joints): the rescue fit
  /// of a limb holds its markers and these joints.
  static constexpr int adjacentJointCapacity = 8;
  /// Longest limb or joint name, in characters.
  static constexpr std::size_t nameCapacity = 31;

  std::size_t limbCount = 0;
  std::size_t jointCount = 0;
  std::size_t markerCount = 0;
  int maxLimbMarkers = 0;
  int maxAdjacentJoints = 0;
  int root = 0;
  std::array<int, MaxLimbs> limbMarkers{};
  std::array<int, MaxLimbs> markerOffset{};
  std::array<int, jointCapacity> jointParent{};
  std::array<int, jointCapacity> jointChild{};
  /// Joints marked `hinge` (a knee, an elbow): one rotation axis.
  std::array<bool, jointCapacity> jointHinge{};
  std::array<int, MaxLimbs> proximalJoint{};
  std::array<int, MaxLimbs> parentLimb{};
  std::array<int, MaxLimbs> distalJointCount{};
  std::array<int, MaxLimbs> firstDistalJoint{};
  std::array<int, MaxLimbs> limbOrder{};
  std::array<int, jointCapacity> jointOrder{};
  std::array<int, MaxMarkers> markerLimb{};

  [[nodiscard]] std::string_view limbName(std::size_t l) const noexcept {
    return limbNames_[l].view();
  }
  [[nodiscard]] std::string_view jointName(std::size_t j) const noexcept {
    return jointNames_[j].view();
  }
  [[nodiscard]] std::optional<int> findLimb(std::string_view name) const noexcept {
    for (std::size_t l = 0; l < limbCount; ++l)
      if (limbName(l) == name) return static_cast<int>(l);
    return std::nullopt;
  }
  [[nodiscard]] std::optional<int> findJoint(std::string_view name) const noexcept {
    for (std::size_t j = 0; j < jointCount; ++j)
      if (jointName(j) == name) return static_cast<int>(j);
    return std::nullopt;
  }
  /// Index of the limb with this name; an unknown name is a set-up error (kiip::Error)
  /// whose message lists the known names, as TopologyTraits::limbIndex.
  [[nodiscard]] int limbIndex(std::string_view name) const {
    if (auto i = findLimb(name)) return *i;
    detail::failUnknownName("limb", name, joinedNames(limbNames_, limbCount));
    return -1;
  }
  [[nodiscard]] int jointIndex(std::string_view name) const {
    if (auto i = findJoint(name)) return *i;
    detail::failUnknownName("joint", name, joinedNames(jointNames_, jointCount));
    return -1;
  }

  /// Checks `limbs` and `joints` as validateTopology does at compile time, plus the
  /// capacities; on success fills `out` (otherwise leaves it unchanged). noexcept, no
  /// allocation. The reason names the limb or joint ("limb 'thigh' has 2 markers; ...").
  static TopologyCheck check(std::span<const LimbSpec> limbs, std::span<const JointSpec> joints,
                             RuntimeTopology& out) noexcept;
  static Status make(std::span<const LimbSpec> limbs, std::span<const JointSpec> joints,
                     RuntimeTopology& out) noexcept {
    return check(limbs, joints, out).status;
  }
  /// As make(), failing with kiip::Error ("topology: <reason>") instead.
  static RuntimeTopology from(std::span<const LimbSpec> limbs,
                              std::span<const JointSpec> joints) {
    RuntimeTopology out;
    if (const Status s = make(limbs, joints, out); !s)
      fail(("topology: " + std::string(s.reason())).c_str());
    return out;
  }
  /// A compile-time topology (FullBody, ArmJig, your own) as a run-time one.
  template <TopologyDescription T>
  static RuntimeTopology of() {
    return from(std::span<const LimbSpec>(T::limbs.data(), T::limbs.size()),
                std::span<const JointSpec>(T::joints.data(), T::joints.size()));
  }

  friend bool operator==(const RuntimeTopology&, const RuntimeTopology&) = default;

 private:
  struct Name {
    std::array<char, nameCapacity> text{};
    unsigned char size = 0;
    [[nodiscard]] std::string_view view() const noexcept { return {text.data(), size}; }
    void set(std::string_view s) noexcept {
      size = static_cast<unsigned char>(s.size());
      for (std::size_t i = 0; i < s.size(); ++i) text[i] = s[i];
    }
    friend bool operator==(const Name& a, const Name& b) noexcept { return a.view() == b.view(); }
  };
  template <std::size_t N>
  static std::string_view joinedNames(const std::array<Name, N>& names, std::size_t count) {
    thread_local std::string joined;
    joined.clear();
    for (std::size_t i = 0; i < count; ++i) {
      if (i > 0) joined += ", ";
      joined += names[i].view();
    }
    return joined;
  }

  std::array<Name, MaxLimbs> limbNames_{};
  std::array<Name, jointCapacity> jointNames_{};
};

namespace detail {

/// snprintf into a Status reason (the topology check's messages).
template <class... Args>
TopologyCheck topologyProblem(int limb, int joint, const char* format, Args... args) noexcept {
  char reason[Status::kCapacity];
  // `format` is always one of this file's literals, passed through this one helper.
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wformat-security"
#pragma clang diagnostic ignored "-Wformat-nonliteral"
#elif defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-security"
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
#endif
  std::snprintf(reason, sizeof reason, format, args...);
#if defined(__clang__)
#pragma clang diagnostic pop
#elif defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
  return {Status(StatusCode::InvalidInput, reason), limb, joint};
}

inline int nameWidth(std::string_view s) noexcept { return static_cast<int>(s.size()); }

inline int indexOfName(std::span<const LimbSpec> items, std::string_view name) noexcept {
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace detail

template <std::size_t MaxLimbs, std::size_t MaxMarkers, int MaxLimbMarkers>
TopologyCheck RuntimeTopology<MaxLimbs, MaxMarkers, MaxLimbMarkers>::check(
    std::span<const LimbSpec> limbs, std::span<const JointSpec> joints,
    RuntimeTopology& out) noexcept {
  using detail::nameWidth;
  using detail::topologyProblem;
  if (limbs.empty()) return topologyProblem(-1, -1, "it has no limbs");
  if (limbs.size() > MaxLimbs)
    return topologyProblem(static_cast<int>(MaxLimbs), -1,
                           "%zu limbs, but this RuntimeTopology holds at most %zu (MaxLimbs)",
                           limbs.size(), MaxLimbs);
  std::size_t markers = 0;
  for (std::size_t i = 0; i < limbs.size(); ++i) {
    const LimbSpec& limb = limbs[i];
    const int l = static_cast<int>(i);
    const std::string_view n = limb.name;
    if (n.size() > nameCapacity)
      return topologyProblem(l, -1, "limb name '%.*s' is longer than %zu characters",
                             nameWidth(n), n.data(), nameCapacity);
    if (!detail::isSnakeCase(n))
      return topologyProblem(l, -1, "limb name '%.*s' is not snake_case ([a-z][a-z0-9_]*)",
                             nameWidth(n), n.data());
    for (std::size_t k = 0; k < i; ++k)
      if (limbs[k].name == n)
        return topologyProblem(l, -1, "two limbs are named '%.*s'", nameWidth(n), n.data());
    if (limb.markers < 3)
      return topologyProblem(l, -1, "limb '%.*s' has %d marker(s); a rigid fit needs at least 3",
                             nameWidth(n), n.data(), limb.markers);
    if (limb.markers > MaxLimbMarkers)
      return topologyProblem(l, -1,
                             "limb '%.*s' has %d markers, but this RuntimeTopology holds at "
                             "most %d on one limb (MaxLimbMarkers)",
                             nameWidth(n), n.data(), limb.markers, MaxLimbMarkers);
    markers += static_cast<std::size_t>(limb.markers);
    if (markers > MaxMarkers)
      return topologyProblem(l, -1,
                             "limb '%.*s' takes the markers to %zu, but this RuntimeTopology "
                             "holds at most %zu (MaxMarkers)",
                             nameWidth(n), n.data(), markers, MaxMarkers);
  }
  if (joints.size() > jointCapacity)
    return topologyProblem(-1, static_cast<int>(jointCapacity),
                           "%zu joints for %zu limbs; a tree of limbs has one joint fewer "
                           "than limbs",
                           joints.size(), limbs.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const JointSpec& joint = joints[j];
    const int at = static_cast<int>(j);
    const std::string_view n = joint.name;
    if (n.size() > nameCapacity)
      return topologyProblem(-1, at, "joint name '%.*s' is longer than %zu characters",
                             nameWidth(n), n.data(), nameCapacity);
    if (!detail::isSnakeCase(n))
      return topologyProblem(-1, at, "joint name '%.*s' is not snake_case ([a-z][a-z0-9_]*)",
                             nameWidth(n), n.data());
    for (std::size_t k = 0; k < j; ++k)
      if (joints[k].name == n)
        return topologyProblem(-1, at, "two joints are named '%.*s'", nameWidth(n), n.data());
    for (const std::string_view limb : {joint.parent, joint.child})
      if (detail::indexOfName(limbs, limb) < 0)
        return topologyProblem(-1, at, "joint '%.*s' names limb '%.*s', which is not a limb",
                               nameWidth(n), n.data(), nameWidth(limb), limb.data());
    if (joint.parent == joint.child)
      return topologyProblem(-1, at, "joint '%.*s' joins limb '%.*s' to itself", nameWidth(n),
                             n.data(), nameWidth(joint.child), joint.child.data());
    for (std::size_t k = 0; k < j; ++k)
      if (joints[k].child == joint.child)
        return topologyProblem(-1, at,
                               "limb '%.*s' is the child of joints '%.*s' and '%.*s'; a limb has "
                               "one parent",
                               nameWidth(joint.child), joint.child.data(),
                               nameWidth(joints[k].name), joints[k].name.data(), nameWidth(n),
                               n.data());
  }
  int roots = 0, first_root = -1;
  for (std::size_t i = 0; i < limbs.size(); ++i) {
    bool is_child = false;
    for (const JointSpec& joint : joints) is_child = is_child || joint.child == limbs[i].name;
    if (is_child) continue;
    if (++roots == 2) {
      const std::string_view a = limbs[static_cast<std::size_t>(first_root)].name;
      const std::string_view b = limbs[i].name;
      return topologyProblem(static_cast<int>(i), -1,
                             "limbs '%.*s' and '%.*s' are both roots (no joint's child); the "
                             "joints must connect all limbs into one tree",
                             nameWidth(a), a.data(), nameWidth(b), b.data());
    }
    first_root = static_cast<int>(i);
  }
  if (roots == 0)
    return topologyProblem(-1, -1,
                           "every limb is some joint's child, so there is no root: the joints "
                           "form a cycle");
  for (std::size_t i = 0; i < limbs.size(); ++i) {
    std::string_view at = limbs[i].name;
    for (std::size_t steps = 0;; ++steps) {
      int via = -1;
      for (std::size_t j = 0; j < joints.size(); ++j)
        if (joints[j].child == at) via = static_cast<int>(j);
      if (via < 0) break;
      if (steps > limbs.size())
        return topologyProblem(-1, via, "the joints form a cycle through limb '%.*s'",
                               nameWidth(at), at.data());
      at = joints[static_cast<std::size_t>(via)].parent;
    }
  }

  // Valid: the tables, as TopologyTraits computes them.
  RuntimeTopology t;
  t.limbCount = limbs.size();
  t.jointCount = joints.size();
  int offset = 0;
  for (std::size_t l = 0; l < limbs.size(); ++l) {
    t.limbNames_[l].set(limbs[l].name);
    t.limbMarkers[l] = limbs[l].markers;
    t.markerOffset[l] = offset;
    for (int m = 0; m < limbs[l].markers; ++m)
      t.markerLimb[static_cast<std::size_t>(offset + m)] = static_cast<int>(l);
    offset += limbs[l].markers;
    t.maxLimbMarkers = std::max(t.maxLimbMarkers, limbs[l].markers);
  }
  t.markerCount = static_cast<std::size_t>(offset);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    t.jointNames_[j].set(joints[j].name);
    t.jointParent[j] = detail::indexOfName(limbs, joints[j].parent);
    t.jointChild[j] = detail::indexOfName(limbs, joints[j].child);
    t.jointHinge[j] = joints[j].hinge;
  }
  for (std::size_t l = 0; l < t.limbCount; ++l) {
    t.proximalJoint[l] = -1;
    t.firstDistalJoint[l] = -1;
    for (std::size_t j = 0; j < t.jointCount; ++j) {
      if (t.jointChild[j] == static_cast<int>(l)) t.proximalJoint[l] = static_cast<int>(j);
      if (t.jointParent[j] == static_cast<int>(l)) {
        ++t.distalJointCount[l];
        if (t.firstDistalJoint[l] < 0) t.firstDistalJoint[l] = static_cast<int>(j);
      }
    }
    const int p = t.proximalJoint[l];
    t.parentLimb[l] = p < 0 ? -1 : t.jointParent[static_cast<std::size_t>(p)];
    if (p < 0) t.root = static_cast<int>(l);
    const int adjacent = t.distalJointCount[l] + (p >= 0 ? 1 : 0);
    if (adjacent > adjacentJointCapacity)
      return topologyProblem(static_cast<int>(l), -1,
                             "limb '%.*s' touches %d joints; at most %d can meet on one limb",
                             nameWidth(limbs[l].name), limbs[l].name.data(), adjacent,
                             adjacentJointCapacity);
    t.maxAdjacentJoints = std::max(t.maxAdjacentJoints, adjacent);
  }
  std::size_t size = 0;
  t.limbOrder[size++] = t.root;
  for (std::size_t head = 0; head < size; ++head)
    for (std::size_t j = 0; j < t.jointCount; ++j)
      if (t.jointParent[j] == t.limbOrder[head]) t.limbOrder[size++] = t.jointChild[j];
  for (std::size_t i = 1; i < t.limbCount; ++i)
    t.jointOrder[i - 1] = t.proximalJoint[static_cast<std::size_t>(t.limbOrder[i])];
  out = t;
  return {};
}

}  // namespace kiip
