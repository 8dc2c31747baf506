// SPDX-License-Identifier: MIT
// The synthetic actor: Kiip's embedded default data source. A procedural humanoid on the
// FullBody topology performing a lead-in, a base pose, a gym and a walk-like performance,
// with exact ground truth for every frame and knobs for noise, dropout, occlusion,
// soft-tissue wobble and realism (synth/realism.hpp: a smaller gym, small clusters, 3-marker
// limbs, asymmetry, cluster artefact). Any frame is generated on demand, in any order,
// without allocating.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "kiip/config.hpp"
#include "kiip/core/marker.hpp"
#include "kiip/core/types.hpp"
#include "kiip/synth/asymmetry.hpp"
#include "kiip/synth/body.hpp"
#include "kiip/synth/cluster_artefact.hpp"
#include "kiip/synth/clusters.hpp"
#include "kiip/synth/motion.hpp"
#include "kiip/synth/realism.hpp"
#include "kiip/synth/rng.hpp"
#include "kiip/topology/presets.hpp"

namespace kiip::synth {

/// What the actor does and how its markers are spoiled. Durations in seconds.
struct ActorOptions {
  std::uint64_t seed = 1;
  double height = 1.75;            ///< metres; proportions scale from it (anthropometric ratios)
  double rate = 120.0;             ///< frames per second
  double leadInSeconds = 0.0;      ///< frames before the base pose in which some marker is hidden
  double gymSeconds = 20.0;        ///< the gym, starting at the base pose
  double performanceSeconds = 10.0;
  double noiseMm = 0.0;            ///< Gaussian sigma per coordinate, millimetres
  double dropout = 0.0;            ///< probability a marker is missing in a frame (never in the base pose)
  int occlusions = 0;              ///< whole-limb occlusion bursts in the performance segment
  double occlusionSeconds = 0.3;
  double tissueMm = 0.0;           ///< soft-tissue wobble: clusters slide this far (at most) relative to the bone
  bool hingeKnees = false;         ///< knees move about their flexion axis only (no twist)
  bool hingeElbows = false;        ///< elbows likewise
  /// The performance walks over planted feet (the stance foot does not slide, the soles stay
  /// level) instead of gliding along a smooth path; for foot-contact and foot-planting work.
  bool plantedFeet = false;
  /// The performance is an overground walk over planned footprints instead (synth/walk.hpp):
  /// heel strike, foot flat with the foot exactly still, toe off; its stances are stances().
  WalkOptions walk{};
  /// How far the actor departs from its generous defaults towards a real capture
  /// (synth/realism.hpp); Realism::harder() is issue 12's preset. The default changes nothing.
  Realism realism{};
};

enum class Segment { LeadIn, BasePose, Gym, Performance };

constexpr std::string_view toString(Segment s) noexcept {
  switch (s) {
    case Segment::LeadIn: return "lead-in";
    case Segment::BasePose: return "base pose";
    case Segment::Gym: return "gym";
    case Segment::Performance: return "performance";
  }
  return "?";
}

/// The exact state of the FullBody actor in one frame (metres, world frame).
template <class S>
struct GroundTruth {
  std::array<Vec3<S>, 16> joints;         ///< world joint centres, topology joint order
  std::array<Mat3<S>, 17> limbRotation;   ///< R_l: rotation of each limb from the base pose
  std::array<Vec3<S>, 17> limbTranslation;///< d_l: a rigid marker at t in the base pose is at R_l t + d_l
  std::array<Mat3<S>, 16> localRotation;  ///< per joint R_parent^T R_child (parent's frame)
  Segment segment = Segment::Gym;
  double time = 0.0;                      ///< seconds, k / rate
};

/// One whole-limb occlusion: every marker of `limb` is missing in frames [begin, end).
struct OcclusionBurst {
  std::size_t limb = 0;
  std::size_t begin = 0;
  std::size_t end = 0;
};

namespace detail {

/// "upper_arm_l_1" ...: limb name, underscore, 1-based index in the limb.
struct MarkerLabels {
  std::array<std::array<char, 24>, Fb::marker_count> text{};
  std::array<std::size_t, Fb::marker_count> size{};
};

inline constexpr MarkerLabels marker_labels = [] {
  MarkerLabels out{};
  std::size_t m = 0;
  for (std::size_t l = 0; l < Fb::limb_count; ++l)
    for (int i = 1; i <= FullBodyTraits::limbMarkers[l]; ++i, ++m) {
      std::size_t at = 0;
      for (char c : FullBodyTraits::limbName(l)) out.text[m][at++] = c;
      out.text[m][at++] = '_';
      if (i >= 10) out.text[m][at++] = static_cast<char>('0' + i / 10);
      out.text[m][at++] = static_cast<char>('0' + i % 10);
      out.size[m] = at;
    }
  return out;
}();

}  // namespace detail

/// The synthetic actor. Segments, in frames: [0, basePoseFrame()) lead-in;
/// basePoseFrame() the base pose (a T-pose, every marker visible) and the gym's first
/// frame; [gymBegin(), gymEnd()) the gym; [performanceBegin(), frameCount()) the
/// performance. Class invariant: everything is fixed at construction; frame() and truth()
/// are pure functions of the frame index.
///
/// **Example**
/// \code
/// kiip::synth::Actor actor({.seed = 7, .noiseMm = 0.5, .occlusions = 2});
/// kiip::MarkerFrame<double, 62> frame;
/// for (std::size_t k = 0; k < actor.frameCount(); ++k) {
///   actor.frame(k, frame);                     // what a reader would deliver
///   auto truth = actor.truth<double>(k);       // what a perfect solver would answer
/// }
/// \endcode
class Actor {
 public:
  using Topology = kiip::FullBody;
  static constexpr std::size_t markerCount = 62;
  static constexpr std::size_t limbCount = 17;
  static constexpr std::size_t jointCount = 16;
  static_assert(FullBodyTraits::markerCount == markerCount &&
                FullBodyTraits::limbCount == limbCount &&
                FullBodyTraits::jointCount == jointCount);

  /// Set-up: validates the options (kiip::fail on a bad one), builds the body, draws the
  /// motion and places the occlusion bursts. Allocates; nothing after it does.
  explicit Actor(const ActorOptions& options = {});

  [[nodiscard]] const ActorOptions& options() const noexcept { return options_; }
  [[nodiscard]] std::size_t frameCount() const noexcept { return layout_.total(); }
  /// First frame with every shown marker visible (= end of the lead-in).
  [[nodiscard]] std::size_t basePoseFrame() const noexcept { return layout_.base(); }
  [[nodiscard]] std::size_t gymBegin() const noexcept { return layout_.base(); }
  [[nodiscard]] std::size_t gymEnd() const noexcept { return layout_.performanceBegin(); }
  [[nodiscard]] std::size_t performanceBegin() const noexcept {
    return layout_.performanceBegin();
  }
  [[nodiscard]] double rate() const noexcept { return layout_.rate; }
  [[nodiscard]] Segment segment(std::size_t k) const noexcept;

  /// The markers of frame k (k < frameCount(); later frames repeat the last one): noise,
  /// dropout, occlusion, wobble and the cluster artefact applied; a missing marker, and a
  /// three-marker limb's absent one in every frame, is Bad with NaN coordinates.
  /// out.count = 62, out.time = k / rate. noexcept, never allocates.
  template <class S>
  void frame(std::size_t k, MarkerFrame<S, 62>& out) const noexcept;

  /// The exact state of frame k, from the same forward kinematics that places the markers.
  template <class S>
  [[nodiscard]] GroundTruth<S> truth(std::size_t k) const noexcept;

  /// Joint centres in the base pose (world, metres).
  [[nodiscard]] Vec3d restJoint(std::size_t joint) const noexcept { return body_.joints[joint]; }
  /// Noise-free, wobble-free base-pose marker positions: the rigid clusters' templates.
  [[nodiscard]] Vec3d restMarker(std::size_t marker) const noexcept {
    return body_.markers[marker];
  }
  /// False for the marker a three-marker limb never shows (Realism::threeMarkerLimbs).
  [[nodiscard]] bool markerShown(std::size_t marker) const noexcept { return !absent_[marker]; }
  /// How many of the 62 markers are ever shown.
  [[nodiscard]] std::size_t shownMarkerCount() const noexcept { return shown_count_; }
  /// The cluster artefact's model (empty without Realism::artefactMm or artefactDeg).
  [[nodiscard]] const ClusterArtefact& artefact() const noexcept { return artefact_; }
  /// The artefact's displacement of limb `limb`'s cluster at frame k, in the limb's
  /// base-pose frame: a shown marker is at R_l (artefact().apply(limb, d, restMarker +
  /// wobble)) + d_l before noise. The identity for a limb without a moving cluster.
  [[nodiscard]] ClusterDisplacement clusterDisplacement(std::size_t limb, std::size_t k) const noexcept {
    if (!artefact_.moves(limb)) return {};
    detail::Pose pose;
    motion_.evaluate(clamp(k), pose);
    return artefact_.displacement(limb, pose.local[artefact_.drivingJoint(limb)]);
  }
  /// Hip to ankle in the base pose, metres.
  [[nodiscard]] double legLength() const noexcept {
    return (body_.joints[detail::Fb::hip[0]] - body_.joints[detail::Fb::ankle[0]]).norm();
  }
  [[nodiscard]] const Body& body() const noexcept { return body_; }
  /// The walk's stances (ground truth of the foot phases), in heel-strike order; empty
  /// unless ActorOptions::walk is enabled.
  [[nodiscard]] std::span<const Stance> stances() const noexcept {
    return motion_.walking() ? std::span<const Stance>(motion_.walkPlan().stances())
                             : std::span<const Stance>();
  }
  /// The walk's plan: foot poses at any time, sole points (heel, ball).
  [[nodiscard]] const detail::WalkPlan& walkPlan() const noexcept { return motion_.walkPlan(); }
  /// The occlusion bursts, in time order, all inside the performance, none overlapping.
  [[nodiscard]] std::span<const OcclusionBurst> occlusionBursts() const noexcept {
    return bursts_;
  }
  /// The soft-tissue offset of a marker at frame k, in its limb's base-pose frame (metres):
  /// the marker is at R_l (restMarker + offset) + d_l before noise. Zero without wobble.
  [[nodiscard]] Vec3d wobble(std::size_t marker, std::size_t k) const noexcept;

  /// Stable label of a marker: limb name and 1-based index, e.g. "upper_arm_l_1".
  static std::string_view markerLabel(std::size_t marker) noexcept {
    return {detail::marker_labels.text[marker].data(), detail::marker_labels.size[marker]};
  }

 private:
  [[nodiscard]] std::size_t clamp(std::size_t k) const noexcept {
    return k < layout_.total() ? k : layout_.total() - 1;
  }
  [[nodiscard]] int occludedLimb(std::size_t k) const noexcept;
  struct WobbleSpan {
    std::uint64_t first = 0;          // first of the four knots that shape this frame
    std::array<double, 4> weight{};   // their B-spline weights, times wobble_axis_
  };
  [[nodiscard]] WobbleSpan wobbleSpan(std::size_t k) const noexcept;
  [[nodiscard]] Vec3d wobbleAt(std::size_t marker, const WobbleSpan& span) const noexcept;

  ActorOptions options_;
  detail::Layout layout_;
  Body body_;
  Motion motion_;
  CounterRng rng_;
  std::vector<OcclusionBurst> bursts_;
  std::size_t burst_slot_ = 1;
  std::uint64_t dropout_threshold_ = 0;  // a marker drops out when its hash is below this
  double noise_ = 0.0;                   // metres
  double wobble_axis_ = 0.0;             // metres per axis, so |offset| <= tissueMm
  std::array<std::uint64_t, markerCount> wobble_key_{};
  ClusterArtefact artefact_;
  std::array<bool, markerCount> absent_{};        // never shown (three-marker limbs)
  std::array<std::size_t, markerCount> shown_{};  // the shown markers, for the lead-in's pick
  std::size_t shown_count_ = markerCount;
};

inline Actor::Actor(const ActorOptions& options) : options_(options), rng_(options.seed) {
  const ActorOptions& o = options_;
  if (!(o.rate > 0.0 && std::isfinite(o.rate))) fail("synthetic actor: rate must be positive");
  if (!(o.leadInSeconds >= 0.0 && o.gymSeconds >= 0.0 && o.performanceSeconds >= 0.0))
    fail("synthetic actor: segment durations must be non-negative");
  if (!(o.noiseMm >= 0.0 && o.tissueMm >= 0.0))
    fail("synthetic actor: noiseMm and tissueMm must be non-negative");
  if (!(o.dropout >= 0.0 && o.dropout < 1.0)) fail("synthetic actor: dropout must be in [0, 1)");
  if (o.occlusions < 0) fail("synthetic actor: occlusions must be non-negative");
  if (!(o.occlusionSeconds > 0.0)) fail("synthetic actor: occlusionSeconds must be positive");
  auto frames = [&](double seconds) {
    return static_cast<std::size_t>(std::llround(seconds * o.rate));
  };
  layout_.rate = o.rate;
  layout_.lead_in = frames(o.leadInSeconds);
  layout_.gym = std::max<std::size_t>(1, frames(o.gymSeconds));
  layout_.performance = frames(o.performanceSeconds);
  if (layout_.total() > (std::size_t{1} << 31)) fail("synthetic actor: too many frames");

  o.realism.validate();
  body_ = Body::make(o.height);
  applyAsymmetry(body_, o.realism.asymmetry, rng_);
  placeClusters(body_, o.realism, rng_);
  artefact_ = ClusterArtefact(body_, o.realism, rng_);
  shown_count_ = 0;
  for (std::size_t m = 0; m < markerCount; ++m) {
    const auto l = static_cast<std::size_t>(FullBodyTraits::markerLimb[m]);
    const auto index = m - static_cast<std::size_t>(FullBodyTraits::markerOffset[l]);
    absent_[m] = (o.realism.threeMarkerLimbs & limbBit(l)) != 0 &&
                 index == Realism::absentMarkerInLimb;
    if (!absent_[m]) shown_[shown_count_++] = m;
  }
  if (o.walk.enabled && o.plantedFeet)
    fail("synthetic actor: walk and plantedFeet are two different performances; choose one");
  if (o.walk.enabled && !(o.walk.speed >= 0.0 && o.walk.standSeconds >= 0.0 &&
                          o.walk.rampSeconds > 0.0 && !std::isinf(o.walk.turnDegrees)))
    fail("synthetic actor: walk's speed and standSeconds must be >= 0, rampSeconds positive");
  motion_ = Motion(body_, layout_, o.seed, o.hingeKnees, o.hingeElbows, o.plantedFeet, o.walk,
                   o.realism.gymRangeScale);

  noise_ = o.noiseMm * 1e-3;
  wobble_axis_ = o.tissueMm * 1e-3 / std::sqrt(3.0);
  dropout_threshold_ = static_cast<std::uint64_t>(o.dropout * 18446744073709551616.0);
  for (std::size_t m = 0; m < markerCount; ++m) wobble_key_[m] = rng_.bits(Stream::Wobble, m);

  if (o.occlusions > 0) {
    const std::size_t n = static_cast<std::size_t>(o.occlusions);
    const std::size_t length = std::max<std::size_t>(1, frames(o.occlusionSeconds));
    burst_slot_ = layout_.performance / n;
    if (burst_slot_ < length + 1)
      fail("synthetic actor: the occlusion bursts do not fit in the performance");
    // One burst per equal slot of the performance, at a random place in it, ending at
    // least one frame before the next slot: never overlapping, never touching.
    bursts_.resize(n);
    std::size_t previous = limbCount;
    for (std::size_t b = 0; b < n; ++b) {
      const std::size_t room = burst_slot_ - length;  // >= 1
      const auto offset = static_cast<std::size_t>(
          rng_.uniform(Stream::Occlusion, b, 0) * static_cast<double>(room));
      OcclusionBurst& burst = bursts_[b];
      burst.begin = layout_.performanceBegin() + b * burst_slot_ + std::min(offset, room - 1);
      burst.end = burst.begin + length;
      std::size_t limb = static_cast<std::size_t>(rng_.bits(Stream::Occlusion, b, 1) % limbCount);
      if (limb == previous) limb = (limb + 1) % limbCount;
      burst.limb = limb;
      previous = limb;
    }
  }
}

inline Segment Actor::segment(std::size_t k) const noexcept {
  if (k < layout_.base()) return Segment::LeadIn;
  if (k == layout_.base()) return Segment::BasePose;
  if (k < layout_.performanceBegin()) return Segment::Gym;
  return Segment::Performance;
}

inline int Actor::occludedLimb(std::size_t k) const noexcept {
  if (bursts_.empty() || k < layout_.performanceBegin()) return -1;
  const std::size_t b = (k - layout_.performanceBegin()) / burst_slot_;
  if (b >= bursts_.size()) return -1;
  const OcclusionBurst& burst = bursts_[b];
  return k >= burst.begin && k < burst.end ? static_cast<int>(burst.limb) : -1;
}

inline Actor::WobbleSpan Actor::wobbleSpan(std::size_t k) const noexcept {
  // A uniform cubic B-spline through random knots, two per second: C2, and never further
  // from zero than its largest knot, so each axis stays within wobble_axis_.
  constexpr double knots_per_second = 2.0;
  const double u = static_cast<double>(clamp(k)) / layout_.rate * knots_per_second;
  const double cell = std::floor(u);
  const double f = u - cell, g = 1.0 - f;
  WobbleSpan span;
  span.first = static_cast<std::uint64_t>(cell);
  span.weight = {g * g * g / 6.0, (3.0 * f * f * f - 6.0 * f * f + 4.0) / 6.0,
                 (-3.0 * f * f * f + 3.0 * f * f + 3.0 * f + 1.0) / 6.0, f * f * f / 6.0};
  for (double& w : span.weight) w *= wobble_axis_;
  return span;
}

inline Vec3d Actor::wobbleAt(std::size_t marker, const WobbleSpan& span) const noexcept {
  Vec3d offset = Vec3d::Zero();
  for (std::uint64_t i = 0; i < 4; ++i) {
    const std::uint64_t h = CounterRng::at(wobble_key_[marker], span.first + i);
    // Three 21-bit knots, one per axis, uniform in [-1, 1).
    const Vec3d knot(static_cast<double>(h & 0x1FFFFF), static_cast<double>((h >> 21) & 0x1FFFFF),
                     static_cast<double>((h >> 42) & 0x1FFFFF));
    offset += span.weight[i] * (knot * (2.0 / 2097152.0) - Vec3d::Ones());
  }
  return offset;
}

inline Vec3d Actor::wobble(std::size_t marker, std::size_t k) const noexcept {
  if (wobble_axis_ == 0.0) return Vec3d::Zero();
  return wobbleAt(marker, wobbleSpan(k));
}

template <class S>
void Actor::frame(std::size_t k, MarkerFrame<S, 62>& out) const noexcept {
  k = clamp(k);
  detail::Pose pose;
  motion_.evaluate(k, pose);

  std::array<double, 3 * markerCount> noise{};
  if (noise_ > 0.0) {
    const std::uint64_t key = rng_.bits(Stream::Noise, k);
    for (std::size_t i = 0; i < noise.size() / 2; ++i)
      CounterRng::gaussianPairOf(CounterRng::at(key, i), noise[2 * i], noise[2 * i + 1]);
  }
  const std::uint64_t drop_key = rng_.bits(Stream::Dropout, k);

  const bool lead_in = k < layout_.base();
  const bool base = k == layout_.base();
  // A lead-in frame hides one marker that is otherwise shown, so that no lead-in frame
  // passes for the base pose (the same pick as ever when every marker is shown).
  std::size_t hidden = markerCount;
  if (lead_in) {
    const std::uint64_t pick = rng_.bits(Stream::LeadIn, k);
    hidden = shown_count_ == markerCount ? pick % markerCount : shown_[pick % shown_count_];
  }
  const int occluded = occludedLimb(k);
  const WobbleSpan span = wobble_axis_ > 0.0 ? wobbleSpan(k) : WobbleSpan{};
  const S nan = std::numeric_limits<S>::quiet_NaN();
  std::array<ClusterDisplacement, limbCount> moved;
  if (artefact_.active())
    for (std::size_t l = 0; l < limbCount; ++l)
      moved[l] = artefact_.displacement(l, pose.local[artefact_.drivingJoint(l)]);

  for (std::size_t m = 0; m < markerCount; ++m) {
    const auto l = static_cast<std::size_t>(FullBodyTraits::markerLimb[m]);
    const bool dropped = !base && dropout_threshold_ != 0 &&
                         CounterRng::at(drop_key, m) < dropout_threshold_;
    Marker<S>& marker = out.markers[m];
    if (m == hidden || dropped || static_cast<int>(l) == occluded || absent_[m]) {
      marker.position = Vec3<S>::Constant(nan);
      marker.quality = MarkerQuality::Bad;
      continue;
    }
    Vec3d p = body_.markers[m];
    if (wobble_axis_ > 0.0) p += wobbleAt(m, span);
    if (artefact_.moves(l)) p = artefact_.apply(l, moved[l], p);
    Vec3d z = pose.R[l] * p + pose.d[l];
    if (noise_ > 0.0) z += noise_ * Vec3d(noise[3 * m], noise[3 * m + 1], noise[3 * m + 2]);
    marker.position = z.cast<S>();
    marker.quality = MarkerQuality::Good;
  }
  out.count = markerCount;
  out.time = static_cast<double>(k) / layout_.rate;
}

template <class S>
GroundTruth<S> Actor::truth(std::size_t k) const noexcept {
  k = clamp(k);
  detail::Pose pose;
  motion_.evaluate(k, pose);
  GroundTruth<S> t;
  for (std::size_t l = 0; l < limbCount; ++l) {
    t.limbRotation[l] = pose.R[l].cast<S>();
    t.limbTranslation[l] = pose.d[l].cast<S>();
  }
  for (std::size_t j = 0; j < jointCount; ++j) {
    t.joints[j] = pose.joints[j].cast<S>();
    t.localRotation[j] = pose.local[j].cast<S>();
  }
  t.segment = segment(k);
  t.time = static_cast<double>(k) / layout_.rate;
  return t;
}

/// The actor's gym frames, as a host's gym capture would hold them (set-up: allocates).
template <class S>
std::vector<MarkerFrame<S, 62>> gymFrames(const Actor& actor) {
  std::vector<MarkerFrame<S, 62>> frames(actor.gymEnd() - actor.gymBegin());
  for (std::size_t k = 0; k < frames.size(); ++k) actor.frame(actor.gymBegin() + k, frames[k]);
  return frames;
}

}  // namespace kiip::synth
