// SPDX-License-Identifier: MIT
// The small compile-time topologies of the real captures (../shared/data, SOURCES.md) and
// each file's labels for their limbs, shared by the real-capture tests and the label-check
// tests on the same files.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <kiip/topology/spec.hpp>

namespace kiip::test {

struct BtkHips {
  static constexpr std::array limbs{LimbSpec{"pelvis", 4}, LimbSpec{"thigh_l", 5},
                                    LimbSpec{"thigh_r", 5}};
  static constexpr std::array joints{JointSpec{"hip_l", "pelvis", "thigh_l"},
                                     JointSpec{"hip_r", "pelvis", "thigh_r"}};
};

const std::array<std::vector<std::string>, 3> btkLabels{
    std::vector<std::string>{"LASI", "RASI", "LPSI", "RPSI"},
    {"LF01", "LF02", "LF03", "LF04", "LF05"},
    {"RF01", "RF02", "RF03", "RF04", "RF05"}};

struct QualisysRightLeg {
  static constexpr std::array limbs{LimbSpec{"pelvis", 4}, LimbSpec{"thigh_r", 3},
                                    LimbSpec{"shank_r", 3}};
  static constexpr std::array joints{JointSpec{"hip_r", "pelvis", "thigh_r"},
                                     JointSpec{"knee_r", "thigh_r", "shank_r"}};
};

const std::array<std::vector<std::string>, 3> qualisysLabels{
    std::vector<std::string>{"LASIS", "RASIS", "LPSIS", "RPSIS"},
    {"RTHI1", "RTHI2", "RTHI3"},
    {"RLEG1", "RLEG2", "RLEG3"}};

struct HybridLegs {
  static constexpr std::array limbs{
      LimbSpec{"pelvis", 3},  LimbSpec{"thigh_r", 4}, LimbSpec{"shank_r", 4}, LimbSpec{"foot_r", 3},
      LimbSpec{"thigh_l", 4}, LimbSpec{"shank_l", 4}, LimbSpec{"foot_l", 3}};
  static constexpr std::array joints{
      JointSpec{"hip_r", "pelvis", "thigh_r"},   JointSpec{"knee_r", "thigh_r", "shank_r"},
      JointSpec{"ankle_r", "shank_r", "foot_r"}, JointSpec{"hip_l", "pelvis", "thigh_l"},
      JointSpec{"knee_l", "thigh_l", "shank_l"}, JointSpec{"ankle_l", "shank_l", "foot_l"}};
};

const std::array<std::vector<std::string>, 7> hybridLabels{
    std::vector<std::string>{"R_ASIS", "L_ASIS", "SACRUM"},
    {"R_THIGH_1", "R_THIGH_2", "R_THIGH_3", "R_THIGH_4"},
    {"R_SHANK_1", "R_SHANK_2", "R_SHANK_3", "R_SHANK_4"},
    {"R_HEEL", "R_MT_1", "R_MT_5"},
    {"L_THIGH_1", "L_THIGH_2", "L_THIGH_3", "L_THIGH_4"},
    {"L_SHANK_1", "L_SHANK_2", "L_SHANK_3", "L_SHANK_4"},
    {"L_HEEL", "L_MT_1", "L_MT_5"}};

struct AmassLegs {
  static constexpr std::array limbs{
      LimbSpec{"pelvis", 4},  LimbSpec{"thigh_r", 4}, LimbSpec{"shank_r", 4}, LimbSpec{"foot_r", 3},
      LimbSpec{"thigh_l", 4}, LimbSpec{"shank_l", 4}, LimbSpec{"foot_l", 3}};
  static constexpr std::array joints = HybridLegs::joints;
};

const std::array<std::vector<std::string>, 7> amassLabels{
    std::vector<std::string>{"PV1", "PV2", "PV3", "pv4"},
    {"RTH1", "RTH2", "RTH3", "RTH4"}, {"RSK1", "RSK2", "RSK3", "RSK4"}, {"RFT1", "RFT2", "RFT3"},
    {"LTH1", "LTH2", "LTH3", "LTH4"}, {"LSK1", "LSK2", "LSK3", "LSK4"}, {"LFT1", "LFT2", "LFT3"}};

}  // namespace kiip::test
