// SPDX-License-Identifier: MIT
// The reader Kiip<> uses when no UseReader<> is given: the synthetic actor for FullBody, the
// synthetic arm jig for ArmJig, a NullReader otherwise. The synthetic readers are only
// declared here, so that a host giving its own reader never compiles the actor; their
// definitions come with <kiip/kiip.hpp> or <kiip/synth/synthetic_reader.hpp>.
#pragma once

#include "kiip/core/marker.hpp"
#include "kiip/io/reader_concept.hpp"
#include "kiip/topology/presets.hpp"
#include "kiip/topology/traits.hpp"

namespace kiip::synth {
template <class S>
class ActorReader;
template <class S>
class ArmJigReader;
}  // namespace kiip::synth

namespace kiip::detail {

template <class Topology, class S>
struct DefaultReaderFor {
  using type = NullReader<MarkerFrame<S, TopologyTraitsOf<Topology>::markerCapacity>>;
};
template <class S>
struct DefaultReaderFor<FullBody, S> {
  using type = synth::ActorReader<S>;
};
template <class S>
struct DefaultReaderFor<ArmJig, S> {
  using type = synth::ArmJigReader<S>;
};

template <class T>
concept CompleteType = requires { sizeof(T); };

/// The reader must be defined where Kiip<> is instantiated: the default one is the synthetic
/// actor, declared above and defined in a header the host may not have included.
template <class Reader>
constexpr bool checkReaderDefined() {
  static_assert(CompleteType<Reader>,
                "kiip: Kiip's reader is an incomplete type. Without UseReader<>, Kiip<> reads "
                "the synthetic actor (FullBody) or arm jig (ArmJig): include <kiip/kiip.hpp> "
                "or <kiip/synth/synthetic_reader.hpp> for it, or give your reader with "
                "UseReader<>");
  return true;
}

}  // namespace kiip::detail
