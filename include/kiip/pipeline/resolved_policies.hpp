// SPDX-License-Identifier: MIT
// Policy resolution for Kiip<Policies...>: the policy of each kind given (or its default),
// the types derived from them (frames, limbs, joints, calibration), and the checks that
// name what a policy lacks, all in one place the pipeline's parts share.
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>

#include "kiip/calibration/calibration.hpp"
#include "kiip/calibration/report.hpp"
#include "kiip/convention/concept.hpp"
#include "kiip/convention/convert.hpp"
#include "kiip/convention/y_up_column.hpp"
#include "kiip/core/limb_state.hpp"
#include "kiip/core/marker.hpp"
#include "kiip/core/scalar_traits.hpp"
#include "kiip/fit/limb_points.hpp"
#include "kiip/io/reader_concept.hpp"
#include "kiip/log/log.hpp"
#include "kiip/pipeline/default_reader.hpp"
#include "kiip/pipeline/policies.hpp"
#include "kiip/retarget/actor_rig.hpp"
#include "kiip/rotation/rotation.hpp"
#include "kiip/topology/presets.hpp"
#include "kiip/topology/runtime.hpp"
#include "kiip/topology/traits.hpp"
#include "kiip/topology/validate.hpp"

namespace kiip::detail {

/// The policies of Kiip<Policies...> and the types that follow from them.
template <class... Policies>
struct ResolvedPolicies {
  static_assert(checkPolicies<Policies...>());

  using Scalar = policy_t<policy_kind::Scalar, double, Policies...>;
  using Topology = policy_t<policy_kind::Topology, FullBody, Policies...>;
  using Rotation = policy_t<policy_kind::Rotation, SvdRotation, Policies...>;
  using Convention = policy_t<policy_kind::Convention, YUpColumn, Policies...>;
  using Log = policy_t<policy_kind::Log, FileLog, Policies...>;
  static constexpr std::size_t gymCapacity =
      capacity<policy_kind::GymCapacity, UseGymCapacity<0>, Policies...>();
  static constexpr std::size_t skeletonCapacity =
      capacity<policy_kind::SkeletonCapacity, UseSkeletonCapacity<128>, Policies...>();
  /// Whether this topology can drive a character (it names its parts as FullBody does).
  static constexpr bool canRetarget = retarget::isRetargetable<Topology>();

  static_assert(kiip::Scalar<Scalar>, "kiip: UseScalar<> takes float or double");
  static_assert(KiipTopology<Topology>,
                "kiip: UseTopology<> needs a RuntimeTopology<> or a type with `static constexpr "
                "std::array limbs` of kiip::LimbSpec and `joints` of kiip::JointSpec");
  using Traits = TopologyTraitsOf<Topology>;
  /// Whether the skeleton is given at run time (UseTopology<RuntimeTopology<...>>).
  static constexpr bool runtimeTopology = Traits::isRuntime;
  /// The sizes of the getters' arrays: the topology's counts, or a RuntimeTopology's
  /// capacities (then topology().limbCount, jointCount and markerCount say how many of
  /// their entries are in use; the rest stay NotCalculated).
  static constexpr std::size_t limbCount = Traits::limbCapacity;
  static constexpr std::size_t jointCount = Traits::jointCapacity;
  static constexpr std::size_t markerCount = Traits::markerCapacity;
  using Frame = MarkerFrame<Scalar, markerCount>;
  /// The reader given, or the default one; where that is only declared (the synthetic actor
  /// without its header), a stand-in, so that the one error is checkReaderDefined's.
  using GivenReader = policy_t<policy_kind::Reader,
                               typename DefaultReaderFor<Topology, Scalar>::type, Policies...>;
  using Reader = std::conditional_t<CompleteType<GivenReader>, GivenReader, NullReader<Frame>>;
  using Host = Convert<Convention>;
  using Limbs = std::array<LimbState<Scalar>, limbCount>;
  using Joints = std::array<JointState<Scalar>, jointCount>;
  using CalibrationType = Calibration<Scalar, Topology>;
  using Report = CalibrationReport<Topology>;

  static_assert(checkRotationMethod<Rotation, double, limbPointCapacity<Topology>>());
  static_assert(checkConvention<Convention>());
  static_assert(checkReaderDefined<GivenReader>());
  static_assert(checkReader<Reader, Frame>());
  static_assert(checkLogPolicy<Log>());
};

}  // namespace kiip::detail
