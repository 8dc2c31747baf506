// SPDX-License-Identifier: MIT
// Named policies for Kiip<Policies...>: each wrapper says which kind it sets, so callers
// give them in any order and leave out any (each kind has a default). Unknown or repeated
// policies are one readable static_assert.
#pragma once

#include <cstddef>
#include <type_traits>

namespace kiip {

namespace policy_kind {
struct Reader {};
struct Rotation {};
struct Scalar {};
struct Convention {};
struct Topology {};
struct Log {};
struct GymCapacity {};
struct SkeletonCapacity {};
}  // namespace policy_kind

/// Where frames come from (a MarkerReader). Default: the synthetic actor (FullBody).
template <class R> struct UseReader { using kind = policy_kind::Reader; using type = R; };
/// How a limb's rotation is fitted (a RotationMethod). Default: SvdRotation.
template <class R> struct UseRotation { using kind = policy_kind::Rotation; using type = R; };
/// float or double. Default: double.
template <class S> struct UseScalar { using kind = policy_kind::Scalar; using type = S; };
/// The host's axes, layout and units (a CoordinateConvention). Default: YUpColumn.
template <class C> struct UseConvention { using kind = policy_kind::Convention; using type = C; };
/// Limbs and joints (a Topology). Default: FullBody.
template <class T> struct UseTopology { using kind = policy_kind::Topology; using type = T; };
/// Diagnostics (a LogPolicy). Default: FileLog (kiip.log).
template <class L> struct UseLog { using kind = policy_kind::Log; using type = L; };
/// Gym frames stored inside the pipeline object, so that capture allocates nothing
/// (embedded builds). Default 0: storage is allocated by captureGymMotion().
template <std::size_t Frames> struct UseGymCapacity {
  using kind = policy_kind::GymCapacity;
  static constexpr std::size_t value = Frames;
};
/// The most character joints the pipeline retargets onto (its output buffers are inside the
/// object). Default: 128.
template <std::size_t Joints> struct UseSkeletonCapacity {
  using kind = policy_kind::SkeletonCapacity;
  static constexpr std::size_t value = Joints;
};

namespace detail {

template <class P>
concept NamedPolicy = requires { typename P::kind; };

template <class Kind, class... Ps>
constexpr int countKind() {
  return (0 + ... + [] {
    if constexpr (NamedPolicy<Ps>)
      return std::is_same_v<typename Ps::kind, Kind> ? 1 : 0;
    else
      return 0;
  }());
}

template <class Kind, class Default, class... Ps>
struct SelectPolicy {
  using type = Default;
};
template <class Kind, class Default, class P, class... Ps>
struct SelectPolicy<Kind, Default, P, Ps...> {
  using type = std::conditional_t<std::is_same_v<typename P::kind, Kind>, P,
                                  typename SelectPolicy<Kind, Default, Ps...>::type>;
};

/// Checks the list once: only named policies, none given twice.
template <class... Ps>
constexpr bool checkPolicies() {
  static_assert((NamedPolicy<Ps> && ...),
                "kiip: Kiip<...> takes only UseReader<>, UseRotation<>, UseScalar<>, "
                "UseConvention<>, UseTopology<>, UseLog<>, UseGymCapacity<> and "
                "UseSkeletonCapacity<>; wrap your type in the one for its kind");
  if constexpr ((NamedPolicy<Ps> && ...)) {
    static_assert(countKind<policy_kind::Reader, Ps...>() <= 1, "kiip: UseReader<> given twice");
    static_assert(countKind<policy_kind::Rotation, Ps...>() <= 1,
                  "kiip: UseRotation<> given twice");
    static_assert(countKind<policy_kind::Scalar, Ps...>() <= 1, "kiip: UseScalar<> given twice");
    static_assert(countKind<policy_kind::Convention, Ps...>() <= 1,
                  "kiip: UseConvention<> given twice");
    static_assert(countKind<policy_kind::Topology, Ps...>() <= 1,
                  "kiip: UseTopology<> given twice");
    static_assert(countKind<policy_kind::Log, Ps...>() <= 1, "kiip: UseLog<> given twice");
    static_assert(countKind<policy_kind::GymCapacity, Ps...>() <= 1,
                  "kiip: UseGymCapacity<> given twice");
    static_assert(countKind<policy_kind::SkeletonCapacity, Ps...>() <= 1,
                  "kiip: UseSkeletonCapacity<> given twice");
  }
  return true;
}

template <class T>
struct DefaultPolicy {
  using type = T;
};

/// The type a policy of `Kind` names among Ps, or Default.
template <class Kind, class Default, class... Ps>
using policy_t = typename SelectPolicy<Kind, DefaultPolicy<Default>, Ps...>::type::type;

/// The value of the capacity policy of `Kind` among Ps, or Default's.
template <class Kind, class Default, class... Ps>
constexpr std::size_t capacity() {
  if constexpr (countKind<Kind, Ps...>() == 0)
    return Default::value;
  else
    return SelectPolicy<Kind, Default, Ps...>::type::value;
}

}  // namespace detail
}  // namespace kiip
