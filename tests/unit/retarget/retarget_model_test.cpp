// SPDX-License-Identifier: MIT
// The retargeter's model and state (pinocchio's Model/Data): one CharacterModel serves two
// actors (each its own RetargetModel and RetargetState), one RetargetModel serves two takes
// (each its own state), with results identical to separate Retargeters and no allocation per
// frame.
#include <boost/test/unit_test.hpp>

#include <cstddef>
#include <memory>

#include <kiip/retarget/retargeter.hpp>
#include <kiip/synth/character.hpp>

#include "allocation_counter.hpp"
#include "solved_take.hpp"

namespace {

namespace rt = kiip::retarget;
using Take = kiip::test::SolvedTake<double>;

const Take& actorA() {
  static const Take take({.seed = 3, .gymSeconds = 12.0, .performanceSeconds = 4.0,
                          .noiseMm = 0.5, .plantedFeet = true});
  return take;
}
const Take& actorB() {
  static const Take take({.seed = 8, .height = 1.6, .gymSeconds = 12.0,
                          .performanceSeconds = 4.0, .noiseMm = 1.0, .plantedFeet = true});
  return take;
}

/// Exactly equal: the same operations on the same numbers.
bool same(const rt::CharacterPose<double>& a, const rt::CharacterPose<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t j = 0; j < a.size(); ++j)
    if (a.worldPosition[j] != b.worldPosition[j] || a.worldRotation[j] != b.worldRotation[j] ||
        a.localRotation[j] != b.localRotation[j] ||
        a.localTranslation[j] != b.localTranslation[j] || a.quality[j] != b.quality[j])
      return false;
  for (std::size_t s = 0; s < 2; ++s)
    if (a.feet[s].contact != b.feet[s].contact || a.feet[s].planting != b.feet[s].planting ||
        a.feet[s].pin != b.feet[s].pin)
      return false;
  return true;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(retarget_model)

BOOST_AUTO_TEST_CASE(one_character_model_serves_two_actors) {
  const Take& a = actorA();
  const Take& b = actorB();
  const auto tc = kiip::synth::makeCharacter(a.actor.body(), {.legScale = 1.1, .aPoseDegrees = 30.0});
  const std::shared_ptr<const rt::CharacterModel> shared = rt::makeCharacterModel(tc.character);
  const rt::RetargetModel<double> model_a(shared, a.calibration);
  const rt::RetargetModel<double> model_b(shared, b.calibration);
  BOOST_TEST(model_a.characterModel().get() == model_b.characterModel().get());
  auto state_a = model_a.makeState();
  auto state_b = model_b.makeState();
  auto out_a = model_a.makePose(), out_b = model_b.makePose();

  // The same, each from a Retargeter of its own.
  rt::Retargeter<double> alone_a(tc.character, a.calibration);
  rt::Retargeter<double> alone_b(tc.character, b.calibration);
  auto ref_a = alone_a.makePose(), ref_b = alone_b.makePose();

  const std::size_t n = std::min(a.poses.size(), b.poses.size());
  bool identical = true;
  int contacts = 0;
  kiip::test::AllocationCounter counter;
  for (std::size_t k = 0; k < n; ++k) {
    model_a.retarget(a.poses[k], state_a, out_a);
    model_b.retarget(b.poses[k], state_b, out_b);
    alone_a.retarget(a.poses[k], ref_a);
    alone_b.retarget(b.poses[k], ref_b);
    identical = identical && same(out_a, ref_a) && same(out_b, ref_b);
    contacts += out_a.feet[0].contact ? 1 : 0;
  }
  BOOST_TEST(counter.count() == 0);
  BOOST_TEST(identical);
  BOOST_TEST(contacts > 0);  // the feet were planted: the state was exercised
  BOOST_TEST(model_a.scale() != model_b.scale());
}

BOOST_AUTO_TEST_CASE(one_retarget_model_serves_two_takes_each_with_its_state) {
  const Take& a = actorA();
  const auto tc = kiip::synth::makeCharacter(a.actor.body(), {.scale = 1.2});
  const rt::RetargetModel<double> model(tc.character, a.calibration);
  // Take 1 from the start, take 2 from the middle: interleaved, they must not disturb
  // each other.
  auto s1 = model.makeState(), s2 = model.makeState();
  auto o1 = model.makePose(), o2 = model.makePose();
  rt::Retargeter<double> r1(tc.character, a.calibration), r2(tc.character, a.calibration);
  auto p1 = r1.makePose(), p2 = r2.makePose();
  const std::size_t half = a.poses.size() / 2;
  bool identical = true;
  kiip::test::AllocationCounter counter;
  for (std::size_t k = 0; k + half < a.poses.size(); ++k) {
    model.retarget(a.poses[k], s1, o1);
    model.retarget(a.poses[half + k], s2, o2);
    r1.retarget(a.poses[k], p1);
    r2.retarget(a.poses[half + k], p2);
    identical = identical && same(o1, p1) && same(o2, p2);
  }
  BOOST_TEST(counter.count() == 0);
  BOOST_TEST(identical);
  // reset() on a state is a new take: the same as a fresh state.
  model.reset(s1);
  auto fresh = model.makeState();
  model.retarget(a.poses[5], s1, o1);
  model.retarget(a.poses[5], fresh, o2);
  BOOST_TEST(same(o1, o2));
}

BOOST_AUTO_TEST_SUITE_END()
