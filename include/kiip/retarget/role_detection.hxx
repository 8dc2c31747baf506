// SPDX-License-Identifier: MIT
// Bodies of detectRoles and describeRoles (role_detection.hpp): joint names read into a
// side and a kind, then the roles chosen structurally.
#pragma once

#include <array>
#include <cstddef>
#include <iterator>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "kiip/retarget/character.hpp"
#include "kiip/retarget/role_detection.hpp"

namespace kiip::retarget {

namespace detail {

/// What a joint's name says it is, before the hierarchy is consulted.
enum class NameKind : std::uint8_t {
  Other, End, Finger,
  Hips, Spine, Chest, Neck, Head,
  Clavicle, Shoulder, UpperArm, UpperArmRoll, Forearm, ForearmRoll, Hand,
  HipWord, Thigh, Shin, Foot, Toe,
};

struct NameInfo {
  int side = -1;  ///< 0 left, 1 right, -1 centre line (or unknown)
  NameKind kind = NameKind::Other;
};

inline char lowerChar(char c) noexcept {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

inline std::string lowerCopy(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = lowerChar(c);
  return out;
}

inline bool startsWith(std::string_view s, std::string_view prefix) noexcept {
  return s.size() >= prefix.size() && s.substr(0, prefix.size()) == prefix;
}

inline bool contains(std::string_view s, std::string_view part) noexcept {
  return s.find(part) != std::string_view::npos;
}

/// Words that may follow a glued one-letter side ("LThumb", "lhand", "RHipJoint"). Only
/// these make a leading l/r a side, so "lowerback" and "lowerneck" stay unsided.
inline bool startsWithLimbWord(std::string_view lower) noexcept {
  constexpr std::array<std::string_view, 31> words{
      "hip",    "upleg",  "upperleg", "thigh",   "leg",      "knee",   "shin",  "calf",
      "ankle",  "foot",   "toe",      "ball",    "collar",   "clavicle", "shoulder", "arm",
      "uparm",  "upperarm", "forearm", "lowerarm", "elbow",   "wrist",  "hand",  "finger",
      "thumb",  "index",  "middle",   "ring",    "pinky",    "little", "shldr"};
  for (std::string_view w : words)
    if (startsWith(lower, w)) return true;
  return false;
}

inline NameKind kindOfWord(std::string_view base) noexcept {
  struct Entry {
    std::string_view word;
    NameKind kind;
  };
  constexpr std::array<Entry, 47> table{{
      {"hips", NameKind::Hips},        {"pelvis", NameKind::Hips},
      {"hip", NameKind::HipWord},      {"spine", NameKind::Spine},
      {"lowerback", NameKind::Spine},  {"back", NameKind::Spine},
      {"upperback", NameKind::Spine},  {"abdomen", NameKind::Spine},
      {"torso", NameKind::Spine},      {"waist", NameKind::Spine},
      {"chest", NameKind::Chest},      {"upperchest", NameKind::Chest},
      {"thorax", NameKind::Chest},     {"ribcage", NameKind::Chest},
      {"neck", NameKind::Neck},        {"lowerneck", NameKind::Neck},
      {"upperneck", NameKind::Neck},   {"head", NameKind::Head},
      {"clavicle", NameKind::Clavicle}, {"collar", NameKind::Clavicle},
      {"collarbone", NameKind::Clavicle}, {"clav", NameKind::Clavicle},
      {"shoulder", NameKind::Shoulder}, {"shldr", NameKind::Shoulder},
      {"arm", NameKind::UpperArm},
      {"upperarm", NameKind::UpperArm}, {"uparm", NameKind::UpperArm},
      {"humerus", NameKind::UpperArm}, {"forearm", NameKind::Forearm},
      {"lowerarm", NameKind::Forearm}, {"elbow", NameKind::Forearm},
      {"hand", NameKind::Hand},        {"wrist", NameKind::Hand},
      {"upleg", NameKind::Thigh},      {"upperleg", NameKind::Thigh},
      {"thigh", NameKind::Thigh},      {"femur", NameKind::Thigh},
      {"leg", NameKind::Shin},         {"lowerleg", NameKind::Shin},
      {"shin", NameKind::Shin},        {"calf", NameKind::Shin},
      {"knee", NameKind::Shin},        {"foot", NameKind::Foot},
      {"ankle", NameKind::Foot},       {"toe", NameKind::Toe},
      {"toes", NameKind::Toe},         {"toebase", NameKind::Toe},
  }};
  for (const Entry& e : table)
    if (e.word == base) return e.kind;
  if (base == "ball") return NameKind::Toe;
  return NameKind::Other;
}

inline bool isSidedKind(NameKind k) noexcept {
  return k >= NameKind::Clavicle && k <= NameKind::Toe;
}

/// What the words of a name (lowercase, separated sides and End words already taken
/// out) say, given the side found so far.
inline NameInfo classifyWords(std::vector<std::string> kept, int side, bool end) {
  NameInfo info;
  info.side = side;
  // A side glued to the first word: "LeftArm", "RightUpLeg", "LThumb", "lhand".
  if (info.side < 0 && !kept.empty()) {
    std::string& first = kept.front();
    if (startsWith(first, "left") && first.size() > 4) {
      info.side = 0;
      first.erase(0, 4);
    } else if (startsWith(first, "right") && first.size() > 5) {
      info.side = 1;
      first.erase(0, 5);
    } else if (first.size() > 1 && (first[0] == 'l' || first[0] == 'r') &&
               startsWithLimbWord(std::string_view(first).substr(1))) {
      info.side = first[0] == 'l' ? 0 : 1;
      first.erase(0, 1);
    }
  }
  std::string base;
  for (const std::string& w : kept)
    for (char c : w)
      if (!(c >= '0' && c <= '9')) base += c;
  // DAZ Genesis splits limb bones into "Bend" and "Twist" halves: lShldrBend is the bone.
  if (base.size() > 4 && std::string_view(base).substr(base.size() - 4) == "bend")
    base.erase(base.size() - 4);
  if (base.size() >= 3 && std::string_view(base).substr(base.size() - 3) == "end") end = true;
  if (end || base == "headtop" || base == "top") {
    info.kind = NameKind::End;
    return info;
  }
  if (base.empty()) return info;

  if (contains(base, "twist") || contains(base, "roll")) {
    if (contains(base, "forearm") || contains(base, "lowerarm") || contains(base, "elbow"))
      info.kind = NameKind::ForearmRoll;
    else if (contains(base, "arm") || contains(base, "shoulder") || contains(base, "shldr"))
      info.kind = NameKind::UpperArmRoll;
    return info;
  }
  constexpr std::array<std::string_view, 11> finger_words{
      "finger", "thumb", "index", "middle", "ring", "pinky",
      "pinkie", "little", "palm",  "carpal", "digit"};
  for (std::string_view f : finger_words)
    if (contains(base, f)) {
      info.kind = NameKind::Finger;
      return info;
    }
  NameKind kind = kindOfWord(base);
  if (base == "hipjoint") kind = NameKind::Other;  // CMU's pelvis-side bone above the thigh
  if (kind == NameKind::HipWord && info.side < 0) kind = NameKind::Hips;
  if (info.side >= 0 && !isSidedKind(kind) && kind != NameKind::HipWord) kind = NameKind::Other;
  if (info.side < 0 && isSidedKind(kind)) kind = NameKind::Other;
  info.kind = kind;
  return info;
}

/// Reads a joint name: strips a namespace ("mixamorig:"), a Maya path ("|"), a Rigify
/// layer prefix ("DEF-"), finds the side and what the rest names.
inline NameInfo parseJointName(std::string_view name) {
  NameInfo info;
  const std::size_t cut = name.find_last_of(":|");
  if (cut != std::string_view::npos) name = name.substr(cut + 1);
  {
    const std::string head = lowerCopy(name.substr(0, 4));
    if (head == "def-" || head == "org-" || head == "mch-" || head == "def_") name.remove_prefix(4);
  }
  // Words split at blanks, '_', '.' and '-'.
  std::vector<std::string_view> words;
  for (std::size_t at = 0; at < name.size();) {
    while (at < name.size() && (name[at] == ' ' || name[at] == '_' || name[at] == '.' ||
                                name[at] == '-' || name[at] == '\t'))
      ++at;
    const std::size_t start = at;
    while (at < name.size() && !(name[at] == ' ' || name[at] == '_' || name[at] == '.' ||
                                 name[at] == '-' || name[at] == '\t'))
      ++at;
    if (at > start) words.push_back(name.substr(start, at - start));
  }
  bool end = false;
  std::vector<std::string> kept;
  for (std::string_view word : words) {
    const std::string w = lowerCopy(word);
    if (w == "l" || w == "left") {
      info.side = 0;
      continue;
    }
    if (w == "r" || w == "right") {
      info.side = 1;
      continue;
    }
    if (w == "end" || w == "site" || w == "nub" || w == "endsite") {
      end = true;
      continue;
    }
    // 3ds Max biped prefixes ("Bip01") name the rig, not the bone.
    if (startsWith(w, "bip") && w.size() > 3 && w[3] >= '0' && w[3] <= '9') continue;
    kept.push_back(w);
  }
  // A leading word may name the rig rather than the bone ("Character1_LeftUpLeg"): when
  // the whole name means nothing, try again without it. Structure keeps helpers found this
  // way (ik_foot_l) out of the chains.
  for (std::size_t first = 0; first < kept.size(); ++first) {
    const NameInfo found = classifyWords(
        std::vector<std::string>(kept.begin() + static_cast<std::ptrdiff_t>(first), kept.end()),
        info.side, end);
    if (found.kind != NameKind::Other || first + 1 == kept.size()) return found;
  }
  return classifyWords({}, info.side, end);
}

/// The hierarchy questions detectRoles asks, answered once.
class RoleSearch {
 public:
  explicit RoleSearch(const Character& c) : c_(c), info_(c.size()), depth_(c.size(), 0) {
    for (std::size_t j = 0; j < c.size(); ++j) {
      info_[j] = parseJointName(c.joints[j].name);
      const int p = c.joints[j].parent;
      depth_[j] = p < 0 ? 0 : depth_[static_cast<std::size_t>(p)] + 1;
    }
  }

  [[nodiscard]] const NameInfo& info(int j) const { return info_[static_cast<std::size_t>(j)]; }

  /// Strictly below `ancestor` (any joint when ancestor is -1).
  [[nodiscard]] bool below(int joint, int ancestor) const noexcept {
    return ancestor < 0 || (joint != ancestor && c_.isAncestor(ancestor, joint));
  }

  /// The joint closest to the root (then first in order) on `side` whose kind is one of
  /// `kinds`, strictly below `under` (if >= 0), not at or below `not_under` (if >= 0), and
  /// not in `taken`.
  template <std::size_t N>
  [[nodiscard]] int closest(int side, const std::array<NameKind, N>& kinds, int under,
                            int not_under = -1, const std::vector<int>& taken = {}) const {
    int best = -1;
    for (std::size_t j = 0; j < c_.size(); ++j) {
      const int ji = static_cast<int>(j);
      const NameInfo& n = info_[j];
      bool kind_ok = false;
      for (NameKind k : kinds) kind_ok = kind_ok || n.kind == k;
      if (!kind_ok || n.side != side || !below(ji, under)) continue;
      if (not_under >= 0 && c_.isAncestor(not_under, ji)) continue;
      bool is_taken = false;
      for (int t : taken) is_taken = is_taken || t == ji;
      if (is_taken) continue;
      if (best < 0 || depth_[j] < depth_[static_cast<std::size_t>(best)]) best = ji;
    }
    return best;
  }

  /// The lowest common ancestor of two joints.
  [[nodiscard]] int commonAncestor(int a, int b) const noexcept {
    while (a != b) {
      if (depth_[static_cast<std::size_t>(a)] >= depth_[static_cast<std::size_t>(b)])
        a = c_.joints[static_cast<std::size_t>(a)].parent;
      else
        b = c_.joints[static_cast<std::size_t>(b)].parent;
      if (a < 0 || b < 0) return -1;
    }
    return a;
  }

 private:
  const Character& c_;
  std::vector<NameInfo> info_;
  std::vector<int> depth_;
};

}  // namespace detail

inline void detectRoles(Character& character) {
  using detail::NameKind;
  for (CharacterJoint& joint : character.joints) joint.role = SkeletonRole::None;
  if (character.joints.empty()) return;
  const detail::RoleSearch search(character);
  auto give = [&](int joint, SkeletonRole role) {
    if (joint >= 0) character.joints[static_cast<std::size_t>(joint)].role = role;
  };
  auto one = [](NameKind k) { return std::array<NameKind, 1>{k}; };

  std::array<int, 2> thigh{-1, -1};
  std::array<int, 2> arm_root{-1, -1};
  for (int side = 0; side < 2; ++side) {
    const auto s = static_cast<std::size_t>(side);
    // Legs. "hip" is the thigh only in schemes without an upleg/thigh name (bvh11's
    // LeftHip); elsewhere it could be a pelvis-side helper.
    int t = search.closest(side, one(NameKind::Thigh), -1);
    if (t < 0) t = search.closest(side, one(NameKind::HipWord), -1);
    const int shin = search.closest(side, one(NameKind::Shin), t);
    const int foot = search.closest(side, one(NameKind::Foot), shin >= 0 ? shin : t);
    const int toe = search.closest(side, one(NameKind::Toe), foot >= 0 ? foot : (shin >= 0 ? shin : t));
    thigh[s] = t;
    give(t, SidedRoles::hip[s]);
    give(shin, SidedRoles::knee[s]);
    give(foot, SidedRoles::ankle[s]);
    give(toe, SidedRoles::toe[s]);

    // Arms. "shoulder" is the clavicle in CMU and Mixamo (LeftShoulder above LeftArm) and
    // the upper arm in bvh11 (LeftCollar above LeftShoulder).
    const int collar = search.closest(side, one(NameKind::Clavicle), -1);
    const int shoulder = search.closest(side, one(NameKind::Shoulder), -1);
    const int upper = search.closest(side, one(NameKind::UpperArm), -1);
    bool shoulder_is_clavicle = false;
    if (shoulder >= 0) {
      if (collar >= 0 && search.below(shoulder, collar))
        shoulder_is_clavicle = false;
      else if (upper >= 0 && search.below(upper, shoulder))
        shoulder_is_clavicle = true;
    }
    int clavicle = collar;
    if (shoulder_is_clavicle && (clavicle < 0 || search.below(clavicle, shoulder)))
      clavicle = shoulder;
    std::array<NameKind, 2> upper_kinds{NameKind::UpperArm, NameKind::UpperArm};
    if (shoulder >= 0 && !shoulder_is_clavicle) upper_kinds[1] = NameKind::Shoulder;
    std::vector<int> taken;
    if (clavicle >= 0) taken.push_back(clavicle);
    const int upper_arm = search.closest(side, upper_kinds, clavicle, -1, taken);
    const int forearm = search.closest(side, one(NameKind::Forearm), upper_arm >= 0 ? upper_arm : clavicle);
    const int hand = search.closest(
        side, one(NameKind::Hand),
        forearm >= 0 ? forearm : (upper_arm >= 0 ? upper_arm : clavicle));
    give(clavicle, SidedRoles::clavicle[s]);
    give(upper_arm, SidedRoles::shoulder[s]);
    give(forearm, SidedRoles::elbow[s]);
    give(hand, SidedRoles::wrist[s]);
    arm_root[s] = clavicle >= 0 ? clavicle : upper_arm;

    // Roll joints lie under the bone they roll with and not under the next bone; a second
    // segment of the same bone (Rigify's upper_arm.L.001) counts as one.
    if (upper_arm >= 0) {
      const int roll = search.closest(
          side, std::array<NameKind, 3>{NameKind::UpperArmRoll, NameKind::UpperArm, upper_kinds[1]},
          upper_arm, forearm, {upper_arm});
      give(roll, SidedRoles::upperArmRoll[s]);
    }
    if (forearm >= 0) {
      const int roll = search.closest(
          side, std::array<NameKind, 2>{NameKind::ForearmRoll, NameKind::Forearm}, forearm, hand,
          {forearm});
      give(roll, SidedRoles::forearmRoll[s]);
    }
  }

  // The centre line.
  int chest = -1;
  if (arm_root[0] >= 0 && arm_root[1] >= 0) chest = search.commonAncestor(arm_root[0], arm_root[1]);
  int hips = -1;
  if (thigh[0] >= 0 && thigh[1] >= 0) {
    hips = search.commonAncestor(thigh[0], thigh[1]);
    // A pelvis bone that carries only the legs (DAZ's pelvis beside the abdomen under
    // "hip") is not the hips: those sit where legs and spine meet.
    if (hips >= 0 && chest >= 0 && !search.below(chest, hips)) {
      const int both = search.commonAncestor(hips, chest);
      if (both >= 0 && both != chest) hips = both;
    }
  }
  if (hips < 0) hips = search.closest(-1, std::array<NameKind, 1>{NameKind::Hips}, -1);
  if (hips < 0) hips = 0;
  if (character.joints[static_cast<std::size_t>(hips)].role != SkeletonRole::None) hips = 0;
  give(hips, SkeletonRole::Hips);

  if (chest < 0 || !search.below(chest, hips))
    chest = search.closest(-1, std::array<NameKind, 1>{NameKind::Chest}, hips);
  if (chest >= 0 && character.joints[static_cast<std::size_t>(chest)].role != SkeletonRole::None)
    chest = -1;
  give(chest, SkeletonRole::Chest);

  const int top = chest >= 0 ? chest : hips;
  int head = search.closest(-1, std::array<NameKind, 1>{NameKind::Head}, top);
  if (head < 0) {
    // No joint named head: the end of the centre-line chain above the chest.
    int at = top;
    for (;;) {
      int next = -1, count = 0;
      for (std::size_t j = 0; j < character.size(); ++j)
        if (character.joints[j].parent == at && search.info(static_cast<int>(j)).side < 0 &&
            search.info(static_cast<int>(j)).kind != NameKind::End &&
            search.info(static_cast<int>(j)).kind != NameKind::Finger &&
            character.joints[j].role == SkeletonRole::None) {
          next = static_cast<int>(j);
          ++count;
        }
      if (count != 1) break;
      at = next;
    }
    if (at != top && chest >= 0) head = at;
  }
  give(head, SkeletonRole::Head);

  // Chains: every joint strictly between their ends.
  auto between = [&](int upper_end, int lower_end, auto role_of) {
    if (upper_end < 0 || lower_end < 0 || !search.below(upper_end, lower_end)) return;
    for (int j = character.joints[static_cast<std::size_t>(upper_end)].parent; j != lower_end && j >= 0;
         j = character.joints[static_cast<std::size_t>(j)].parent)
      if (character.joints[static_cast<std::size_t>(j)].role == SkeletonRole::None)
        give(j, role_of(j));
  };
  if (chest >= 0) {
    between(chest, hips, [](int) { return SkeletonRole::Spine; });
    between(head, chest, [](int) { return SkeletonRole::Neck; });
  } else {
    // Without a chest the names tell spine from neck.
    between(head, hips, [&](int j) {
      return search.info(j).kind == NameKind::Neck ? SkeletonRole::Neck : SkeletonRole::Spine;
    });
  }
}

inline std::string describeRoles(const Character& character) {
  std::string found;
  std::string missing;
  std::size_t roles = 0;
  for (std::size_t r = 0; r < skeletonRoleCount; ++r) {
    const auto role = static_cast<SkeletonRole>(r);
    std::string names;
    for (const CharacterJoint& joint : character.joints)
      if (joint.role == role) {
        if (!names.empty()) names += ", ";
        names += joint.name;
      }
    if (names.empty()) {
      if (!missing.empty()) missing += ", ";
      missing += roleName(role);
    } else {
      ++roles;
      found += "  ";
      found += roleName(role);
      found += ": ";
      found += names;
      found += '\n';
    }
  }
  std::size_t with_role = 0;
  for (const CharacterJoint& joint : character.joints)
    with_role += joint.role != SkeletonRole::None ? 1 : 0;
  std::string out = "roles: " + std::to_string(roles) + " of " +
                    std::to_string(skeletonRoleCount) + " on " + std::to_string(with_role) +
                    " of " + std::to_string(character.size()) + " joints\n";
  out += found;
  out += "missing: ";
  out += missing.empty() ? std::string("none") : missing;
  out += '\n';
  return out;
}

}  // namespace kiip::retarget
