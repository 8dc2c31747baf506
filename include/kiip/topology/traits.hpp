// SPDX-License-Identifier: MIT
// Everything the pipeline needs to know about a topology, computed at compile time:
// counts, marker layout, parent/child relations, a root-first solve order, and look-up by
// name at run time. Instantiating TopologyTraits<T> validates T with readable messages.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "kiip/config.hpp"
#include "kiip/topology/validate.hpp"

namespace kiip {

namespace detail {
void failUnknownName(std::string_view kind, std::string_view name, std::string_view known);
}

template <TopologyDescription T>
struct TopologyTraits {
  static constexpr TopologyError error = validateTopology<T>();
  static_assert(error != TopologyError::NoLimbs, "kiip topology: it has no limbs");
  static_assert(error != TopologyError::BadLimbName,
                "kiip topology: a limb name is empty or not snake_case ([a-z][a-z0-9_]*)");
  static_assert(error != TopologyError::DuplicateLimbName,
                "kiip topology: two limbs have the same name");
  static_assert(error != TopologyError::TooFewMarkers,
                "kiip topology: a limb has fewer than 3 markers; a rigid fit needs 3");
  static_assert(error != TopologyError::BadJointName,
                "kiip topology: a joint name is empty or not snake_case ([a-z][a-z0-9_]*)");
  static_assert(error != TopologyError::DuplicateJointName,
                "kiip topology: two joints have the same name");
  static_assert(error != TopologyError::UnknownLimb,
                "kiip topology: a joint names a parent or child limb that is not in `limbs`");
  static_assert(error != TopologyError::SelfJoint,
                "kiip topology: a joint joins a limb to itself (parent == child)");
  static_assert(error != TopologyError::TwoParents,
                "kiip topology: a limb is the child of two joints; each limb has one parent");
  static_assert(error != TopologyError::NoRoot,
                "kiip topology: there is no root limb (every limb is a child): the joints "
                "form a cycle");
  static_assert(error != TopologyError::SeveralRoots,
                "kiip topology: more than one limb is no joint's child; the limbs are not "
                "connected into one tree with exactly one root");
  static_assert(error != TopologyError::Cycle,
                "kiip topology: the joints form a cycle; a limb never reaches the root");

  static constexpr bool valid = error == TopologyError::None;
  /// A compile-time topology; RuntimeTopology has the same members as run-time values.
  static constexpr bool isRuntime = false;
  static constexpr std::size_t limbCount = T::limbs.size();
  static constexpr std::size_t jointCount = T::joints.size();

 private:
  template <class F>
  static constexpr auto perLimb(F f) {
    std::array<int, limbCount> out{};
    if constexpr (valid)
      for (std::size_t l = 0; l < limbCount; ++l) out[l] = f(l);
    return out;
  }
  template <class F>
  static constexpr auto perJoint(F f) {
    std::array<int, jointCount> out{};
    if constexpr (valid)
      for (std::size_t j = 0; j < jointCount; ++j) out[j] = f(j);
    return out;
  }

 public:
  /// Markers on each limb.
  static constexpr std::array<int, limbCount> limbMarkers =
      perLimb([](std::size_t l) { return T::limbs[l].markers; });
  /// Index of each limb's first marker in a frame: markers are laid out limb by limb.
  static constexpr std::array<int, limbCount> markerOffset = [] {
    std::array<int, limbCount> out{};
    int at = 0;
    for (std::size_t l = 0; l < limbCount; ++l) {
      out[l] = at;
      at += T::limbs[l].markers;
    }
    return out;
  }();
  static constexpr std::size_t markerCount = [] {
    std::size_t n = 0;
    for (const auto& limb : T::limbs) n += static_cast<std::size_t>(limb.markers);
    return n;
  }();
  static constexpr int maxLimbMarkers = [] {
    int n = 0;
    for (const auto& limb : T::limbs) n = limb.markers > n ? limb.markers : n;
    return n;
  }();

  static constexpr std::array<int, jointCount> jointParent = perJoint(
      [](std::size_t j) { return detail::indexOfName(T::limbs, T::joints[j].parent); });
  static constexpr std::array<int, jointCount> jointChild = perJoint(
      [](std::size_t j) { return detail::indexOfName(T::limbs, T::joints[j].child); });
  /// Joints marked `hinge`.
  static constexpr std::array<bool, jointCount> jointHinge = [] {
    std::array<bool, jointCount> out{};
    for (std::size_t j = 0; j < jointCount; ++j) out[j] = T::joints[j].hinge;
    return out;
  }();

  /// The joint whose child is this limb; -1 for the root.
  static constexpr std::array<int, limbCount> proximalJoint = perLimb([](std::size_t l) {
    for (std::size_t j = 0; j < jointCount; ++j)
      if (jointChild[j] == static_cast<int>(l)) return static_cast<int>(j);
    return -1;
  });
  /// The limb's parent limb; -1 for the root.
  static constexpr std::array<int, limbCount> parentLimb = perLimb([](std::size_t l) {
    const int j = proximalJoint[l];
    return j < 0 ? -1 : jointParent[static_cast<std::size_t>(j)];
  });
  /// The one limb without a parent.
  static constexpr int root = [] {
    for (std::size_t l = 0; l < limbCount; ++l)
      if (proximalJoint[l] < 0) return static_cast<int>(l);
    return 0;
  }();
  /// Joints whose parent is this limb (its distal joints), counted.
  static constexpr std::array<int, limbCount> distalJointCount = perLimb([](std::size_t l) {
    int n = 0;
    for (std::size_t j = 0; j < jointCount; ++j) n += jointParent[j] == static_cast<int>(l);
    return n;
  });
  /// The most joints any limb touches (its proximal joint and its distal joints).
  static constexpr int maxAdjacentJoints = [] {
    int n = 0;
    for (std::size_t l = 0; l < limbCount; ++l) {
      const int adjacent = distalJointCount[l] + (proximalJoint[l] >= 0 ? 1 : 0);
      n = adjacent > n ? adjacent : n;
    }
    return n;
  }();
  /// The first distal joint in declaration order (the one a limb's length is measured to);
  /// -1 for a leaf limb.
  static constexpr std::array<int, limbCount> firstDistalJoint = perLimb([](std::size_t l) {
    for (std::size_t j = 0; j < jointCount; ++j)
      if (jointParent[j] == static_cast<int>(l)) return static_cast<int>(j);
    return -1;
  });
  /// Limbs from the root outwards: every limb comes after its parent.
  static constexpr std::array<int, limbCount> limbOrder = [] {
    std::array<int, limbCount> out{};
    if constexpr (valid) {
      std::size_t size = 0;
      out[size++] = root;
      for (std::size_t head = 0; head < size; ++head)
        for (std::size_t j = 0; j < jointCount; ++j)
          if (jointParent[j] == out[head]) out[size++] = jointChild[j];
    }
    return out;
  }();
  /// Joints from the root outwards: a joint comes after its parent limb's proximal joint.
  static constexpr std::array<int, jointCount> jointOrder = [] {
    std::array<int, jointCount> out{};
    std::size_t size = 0;
    for (std::size_t i = 1; i < limbCount; ++i)
      out[size++] = proximalJoint[static_cast<std::size_t>(limbOrder[i])];
    return out;
  }();
  /// The limb each marker belongs to.
  static constexpr std::array<int, markerCount> markerLimb = [] {
    std::array<int, markerCount> out{};
    std::size_t at = 0;
    for (std::size_t l = 0; l < limbCount; ++l)
      for (int m = 0; m < T::limbs[l].markers; ++m) out[at++] = static_cast<int>(l);
    return out;
  }();

  /// The sizes of the arrays that hold a pose, a calibration or a frame: for a
  /// compile-time topology, its counts (RuntimeTopology: its capacities).
  static constexpr std::size_t limbCapacity = limbCount;
  static constexpr std::size_t jointCapacity = jointCount;
  static constexpr std::size_t markerCapacity = markerCount;
  static constexpr int limbMarkerCapacity = maxLimbMarkers;
  static constexpr int adjacentJointCapacity = maxAdjacentJoints;

  /// Every object of this type describes the same topology.
  friend constexpr bool operator==(const TopologyTraits&, const TopologyTraits&) noexcept {
    return true;
  }

  static constexpr std::string_view limbName(std::size_t l) noexcept { return T::limbs[l].name; }
  static constexpr std::string_view jointName(std::size_t j) noexcept { return T::joints[j].name; }

  /// Index of the limb with this name, or nullopt. Never allocates.
  static constexpr std::optional<int> findLimb(std::string_view name) noexcept {
    const int i = detail::indexOfName(T::limbs, name);
    return i < 0 ? std::nullopt : std::optional<int>(i);
  }
  static constexpr std::optional<int> findJoint(std::string_view name) noexcept {
    const int i = detail::indexOfName(T::joints, name);
    return i < 0 ? std::nullopt : std::optional<int>(i);
  }
  /// Index of the limb with this name; an unknown name is a set-up error whose message
  /// lists the known names ("unknown limb 'uper_arm_l'; known limbs: ...").
  static int limbIndex(std::string_view name) {
    if (auto i = findLimb(name)) return *i;
    detail::failUnknownName("limb", name, namesOf(T::limbs));
    return -1;
  }
  static int jointIndex(std::string_view name) {
    if (auto i = findJoint(name)) return *i;
    detail::failUnknownName("joint", name, namesOf(T::joints));
    return -1;
  }

 private:
  template <class Array>
  static std::string_view namesOf(const Array& items) {
    static const auto joined = [&] {
      std::array<char, 2048> buffer{};
      std::size_t at = 0;
      for (const auto& item : items) {
        for (char c : item.name)
          if (at + 3 < buffer.size()) buffer[at++] = c;
        if (at + 3 < buffer.size()) {
          buffer[at++] = ',';
          buffer[at++] = ' ';
        }
      }
      if (at >= 2) at -= 2;
      return std::pair{buffer, at};
    }();
    return {joined.first.data(), joined.second};
  }
};

namespace detail {
template <class T>
struct TraitsOf {
  using type = TopologyTraits<T>;
};
template <class T>
  requires(T::isRuntime)
struct TraitsOf<T> {
  using type = T;
};
}  // namespace detail

/// What the pipeline reads a topology through: TopologyTraits<T> (an empty type whose
/// members are constants) for a compile-time topology, the RuntimeTopology object itself
/// otherwise. Both have the same member names; code holds one as `const Traits& topology`
/// and writes `topology.limbMarkers[l]`, `topology.limbCount`, and sizes its arrays with
/// the capacities (Traits::limbCapacity, ...).
template <class T>
using TopologyTraitsOf = typename detail::TraitsOf<T>::type;

/// A type UseTopology<> takes: a compile-time topology description or a RuntimeTopology.
template <class T>
concept KiipTopology = TopologyDescription<T> || requires {
  requires T::isRuntime;
  T::limbCapacity;
};

namespace detail {
inline void failUnknownName(std::string_view kind, std::string_view name,
                            std::string_view known) {
  std::array<char, 2300> message{};
  std::size_t at = 0;
  auto put = [&](std::string_view s) {
    for (char c : s)
      if (at + 1 < message.size()) message[at++] = c;
  };
  put("unknown ");
  put(kind);
  put(" '");
  put(name);
  put("'; known ");
  put(kind);
  put("s: ");
  put(known);
  fail(message.data());
}
}  // namespace detail

}  // namespace kiip
