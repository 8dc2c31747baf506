// SPDX-License-Identifier: MIT
// detectRoles on each common naming scheme, written out as skeletons with realistic offsets;
// every joint's expected role is stated next to it. Also side detection, the structural
// reading of "shoulder", roll joints that are and are not on their bone, and describeRoles.
#include <boost/test/unit_test.hpp>

#include <kiip/io/bvh.hpp>
#include <kiip/retarget/character_bvh.hpp>
#include <kiip/retarget/role_detection.hpp>

#include <string>
#include <vector>

#include "role_test_support.hpp"

namespace {

using kiip::SkeletonRole;
using kiip::retarget::Character;
using kiip::retarget::characterFromBvh;
using kiip::retarget::detectRoles;
using kiip::test::checkRoles;
using kiip::test::makeCharacter;
using kiip::test::RoleJoint;

Character viaBvh(const std::vector<RoleJoint>& joints) {
  return characterFromBvh(kiip::io::parseBvh(kiip::test::bvhText(joints), "scheme.bvh"));
}

Character detected(const std::vector<RoleJoint>& joints) {
  Character c = makeCharacter(joints);
  detectRoles(c);
  return c;
}

// CMU's ASF-derived BVH (cgspeed / bandai style), units of the ASF (about 5.6 cm).
const std::vector<RoleJoint> cmu = {
    {"Hips", "", 0, 16.6, 0, "hips"},
    {"LHipJoint", "Hips", 0, 0, 0, "none"},
    {"LeftUpLeg", "LHipJoint", 1.36, -1.79, 0.84, "hip_l"},
    {"LeftLeg", "LeftUpLeg", 2.44, -6.71, 0, "knee_l"},
    {"LeftFoot", "LeftLeg", 2.56, -7.04, 0, "ankle_l"},
    {"LeftToeBase", "LeftFoot", 0.16, -0.44, 2.18, "toe_l"},
    {"RHipJoint", "Hips", 0, 0, 0, "none"},
    {"RightUpLeg", "RHipJoint", -1.31, -1.79, 0.84, "hip_r"},
    {"RightLeg", "RightUpLeg", -2.54, -6.98, 0, "knee_r"},
    {"RightFoot", "RightLeg", -2.57, -7.06, 0, "ankle_r"},
    {"RightToeBase", "RightFoot", -0.15, -0.43, 2.22, "toe_r"},
    {"LowerBack", "Hips", 0, 0, 0, "spine"},
    {"Spine", "LowerBack", 0.03, 2.04, -0.11, "spine"},
    {"Spine1", "Spine", 0.02, 2.05, -0.04, "chest"},
    {"Neck", "Spine1", 0, 0, 0, "neck"},
    {"Neck1", "Neck", -0.02, 1.63, 0.07, "neck"},
    {"Head", "Neck1", -0.05, 1.68, -0.04, "head"},
    {"LeftShoulder", "Spine1", 0, 0, 0, "clavicle_l"},
    {"LeftArm", "LeftShoulder", 3.36, 1.2, 0, "shoulder_l"},
    {"LeftForeArm", "LeftArm", 4.98, 0, 0, "elbow_l"},
    {"LeftHand", "LeftForeArm", 3.48, 0, 0, "wrist_l"},
    {"LeftFingerBase", "LeftHand", 0, 0, 0, "none"},
    {"LeftHandIndex1", "LeftFingerBase", 0.71, 0, 0, "none"},
    {"LThumb", "LeftHand", 0, 0, 0, "none"},
    {"RightShoulder", "Spine1", 0, 0, 0, "clavicle_r"},
    {"RightArm", "RightShoulder", -3.13, 1.2, 0, "shoulder_r"},
    {"RightForeArm", "RightArm", -5.24, 0, 0, "elbow_r"},
    {"RightHand", "RightForeArm", -3.45, 0, 0, "wrist_r"},
    {"RightFingerBase", "RightHand", 0, 0, 0, "none"},
    {"RightHandIndex1", "RightFingerBase", -0.7, 0, 0, "none"},
    {"RThumb", "RightHand", 0, 0, 0, "none"},
};

// The bvh11 conversion of CMU subject 131 (centimetres): "shoulder" is the upper arm here.
const std::vector<RoleJoint> bvh11 = {
    {"Hips", "", 0, 95, 0, "hips"},
    {"LHipJoint", "Hips", 0, 0, 0, "none"},
    {"LeftHip", "LHipJoint", 9.2, -10.3, 4.8, "hip_l"},
    {"LeftKnee", "LeftHip", 13.9, -38.2, 0, "knee_l"},
    {"LeftAnkle", "LeftKnee", 14.4, -39.6, 0, "ankle_l"},
    {"LeftToe", "LeftAnkle", 0.9, -2.6, 12.4, "toe_l"},
    {"RHipJoint", "Hips", 0, 0, 0, "none"},
    {"RightHip", "RHipJoint", -9.2, -10.3, 4.8, "hip_r"},
    {"RightKnee", "RightHip", -13.9, -38.2, 0, "knee_r"},
    {"RightAnkle", "RightKnee", -14.4, -39.6, 0, "ankle_r"},
    {"RightToe", "RightAnkle", -0.9, -2.6, 12.4, "toe_r"},
    {"lowerback", "Hips", 0.1, 11.5, -0.6, "spine"},
    {"Chest", "lowerback", 0.1, 11.6, -0.2, "spine"},
    {"Chest2", "Chest", 0, 11.7, 0.1, "chest"},
    {"lowerneck", "Chest2", -0.1, 9.3, 0.4, "neck"},
    {"Neck", "lowerneck", -0.3, 9.6, -0.2, "neck"},
    {"Head", "Neck", -0.1, 9.5, 0.5, "head"},
    {"LeftCollar", "Chest2", 0, 8, 0, "clavicle_l"},
    {"LeftShoulder", "LeftCollar", 19.1, 0, 0, "shoulder_l"},
    {"LeftElbow", "LeftShoulder", 28.3, 0, 0, "elbow_l"},
    {"LeftWrist", "LeftElbow", 19.8, 0, 0, "wrist_l"},
    {"lhand", "LeftWrist", 4, 0, 0, "none"},
    {"LFingers", "lhand", 4, 0, 0, "none"},
    {"LThumb", "LeftWrist", 3, 0, 3, "none"},
    {"RightCollar", "Chest2", 0, 8, 0, "clavicle_r"},
    {"RightShoulder", "RightCollar", -19.1, 0, 0, "shoulder_r"},
    {"RightElbow", "RightShoulder", -28.3, 0, 0, "elbow_r"},
    {"RightWrist", "RightElbow", -19.8, 0, 0, "wrist_r"},
    {"rhand", "RightWrist", -4, 0, 0, "none"},
    {"RFingers", "rhand", -4, 0, 0, "none"},
    {"RThumb", "RightWrist", -3, 0, 3, "none"},
};

// pymo's AV_8Walk files: one spine joint carrying head and arms, no neck. The spine joint
// is the chest (where the arms meet); the spine chain between hips and chest is empty.
const std::vector<RoleJoint> pymo = {
    {"Hips", "", 0, 90, 0, "hips"},
    {"Spine", "Hips", 0, 25, 0, "chest"},
    {"Head", "Spine", 0, 30, 0, "head"},
    {"LeftShoulder", "Spine", 5, 20, 0, "clavicle_l"},
    {"LeftArm", "LeftShoulder", 12, 0, 0, "shoulder_l"},
    {"LeftForeArm", "LeftArm", 27, 0, 0, "elbow_l"},
    {"LeftHand", "LeftForeArm", 24, 0, 0, "wrist_l"},
    {"LeftHandThumb1", "LeftHand", 3, 0, 3, "none"},
    {"LeftHand_End", "LeftHand", 8, 0, 0, "none"},
    {"RightShoulder", "Spine", -5, 20, 0, "clavicle_r"},
    {"RightArm", "RightShoulder", -12, 0, 0, "shoulder_r"},
    {"RightForeArm", "RightArm", -27, 0, 0, "elbow_r"},
    {"RightHand", "RightForeArm", -24, 0, 0, "wrist_r"},
    {"RightHandThumb1", "RightHand", -3, 0, 3, "none"},
    {"RightHand_End", "RightHand", -8, 0, 0, "none"},
    {"LeftUpLeg", "Hips", 9, -5, 0, "hip_l"},
    {"LeftLeg", "LeftUpLeg", 0, -42, 0, "knee_l"},
    {"LeftFoot", "LeftLeg", 0, -40, 0, "ankle_l"},
    {"LeftToeBase", "LeftFoot", 0, -6, 13, "toe_l"},
    {"RightUpLeg", "Hips", -9, -5, 0, "hip_r"},
    {"RightLeg", "RightUpLeg", 0, -42, 0, "knee_r"},
    {"RightFoot", "RightLeg", 0, -40, 0, "ankle_r"},
    {"RightToeBase", "RightFoot", 0, -6, 13, "toe_r"},
};

// Mixamo (centimetres), with its namespace, end joints and fingers.
const std::vector<RoleJoint> mixamo = {
    {"mixamorig:Hips", "", 0, 99, 0, "hips"},
    {"mixamorig:Spine", "mixamorig:Hips", 0, 9.9, -1.2, "spine"},
    {"mixamorig:Spine1", "mixamorig:Spine", 0, 11.6, 0, "spine"},
    {"mixamorig:Spine2", "mixamorig:Spine1", 0, 13.2, 0, "chest"},
    {"mixamorig:Neck", "mixamorig:Spine2", 0, 14.9, 1.5, "neck"},
    {"mixamorig:Head", "mixamorig:Neck", 0, 9.5, 2.9, "head"},
    {"mixamorig:HeadTop_End", "mixamorig:Head", 0, 18.4, 6.4, "none"},
    {"mixamorig:LeftShoulder", "mixamorig:Spine2", 6.1, 9.1, 0.1, "clavicle_l"},
    {"mixamorig:LeftArm", "mixamorig:LeftShoulder", 12.9, 0, 0, "shoulder_l"},
    {"mixamorig:LeftForeArm", "mixamorig:LeftArm", 27.4, 0, 0, "elbow_l"},
    {"mixamorig:LeftHand", "mixamorig:LeftForeArm", 27.6, 0, 0, "wrist_l"},
    {"mixamorig:LeftHandThumb1", "mixamorig:LeftHand", 2.5, -0.5, 2.8, "none"},
    {"mixamorig:LeftHandThumb2", "mixamorig:LeftHandThumb1", 2.9, 0, 0, "none"},
    {"mixamorig:LeftHandIndex1", "mixamorig:LeftHand", 9.5, 0.3, 2.6, "none"},
    {"mixamorig:LeftHandIndex2", "mixamorig:LeftHandIndex1", 3.2, 0, 0, "none"},
    {"mixamorig:LeftHandMiddle1", "mixamorig:LeftHand", 9.6, 0, 0.5, "none"},
    {"mixamorig:LeftHandRing1", "mixamorig:LeftHand", 9.2, 0, -1.5, "none"},
    {"mixamorig:LeftHandPinky1", "mixamorig:LeftHand", 8.4, 0, -3.4, "none"},
    {"mixamorig:RightShoulder", "mixamorig:Spine2", -6.1, 9.1, 0.1, "clavicle_r"},
    {"mixamorig:RightArm", "mixamorig:RightShoulder", -12.9, 0, 0, "shoulder_r"},
    {"mixamorig:RightForeArm", "mixamorig:RightArm", -27.4, 0, 0, "elbow_r"},
    {"mixamorig:RightHand", "mixamorig:RightForeArm", -27.6, 0, 0, "wrist_r"},
    {"mixamorig:RightHandThumb1", "mixamorig:RightHand", -2.5, -0.5, 2.8, "none"},
    {"mixamorig:RightHandIndex1", "mixamorig:RightHand", -9.5, 0.3, 2.6, "none"},
    {"mixamorig:LeftUpLeg", "mixamorig:Hips", 9.1, -6.7, -0.2, "hip_l"},
    {"mixamorig:LeftLeg", "mixamorig:LeftUpLeg", 0, -41.9, 0.3, "knee_l"},
    {"mixamorig:LeftFoot", "mixamorig:LeftLeg", 0, -40.3, -2.9, "ankle_l"},
    {"mixamorig:LeftToeBase", "mixamorig:LeftFoot", 0, -8.9, 10.6, "toe_l"},
    {"mixamorig:LeftToe_End", "mixamorig:LeftToeBase", 0, 0, 8.9, "none"},
    {"mixamorig:RightUpLeg", "mixamorig:Hips", -9.1, -6.7, -0.2, "hip_r"},
    {"mixamorig:RightLeg", "mixamorig:RightUpLeg", 0, -41.9, 0.3, "knee_r"},
    {"mixamorig:RightFoot", "mixamorig:RightLeg", 0, -40.3, -2.9, "ankle_r"},
    {"mixamorig:RightToeBase", "mixamorig:RightFoot", 0, -8.9, 10.6, "toe_r"},
    {"mixamorig:RightToe_End", "mixamorig:RightToeBase", 0, 0, 8.9, "none"},
};

// Blender Rigify's deform bones (metres, z-up as Blender exports): DEF- prefix, .L/.R, and
// the second segments of the arm bones (.001) as roll joints. The leg's second thigh
// segment has no role (there are no leg roll roles).
const std::vector<RoleJoint> rigify = {
    {"DEF-spine", "", 0, 0.05, 1.0, "hips"},
    {"DEF-pelvis.L", "DEF-spine", 0, 0, 0, "none"},
    {"DEF-pelvis.R", "DEF-spine", 0, 0, 0, "none"},
    {"DEF-spine.001", "DEF-spine", 0, 0, 0.1, "spine"},
    {"DEF-spine.002", "DEF-spine.001", 0, 0, 0.12, "spine"},
    {"DEF-chest", "DEF-spine.002", 0, 0, 0.13, "chest"},
    {"DEF-neck", "DEF-chest", 0, 0, 0.18, "neck"},
    {"DEF-head", "DEF-neck", 0, 0, 0.1, "head"},
    {"DEF-breast.L", "DEF-chest", 0.1, -0.1, 0, "none"},
    {"DEF-shoulder.L", "DEF-chest", 0.02, -0.01, 0.14, "clavicle_l"},
    {"DEF-upper_arm.L", "DEF-shoulder.L", 0.17, 0.03, -0.01, "shoulder_l"},
    {"DEF-upper_arm.L.001", "DEF-upper_arm.L", 0.14, 0, -0.01, "upper_arm_roll_l"},
    {"DEF-forearm.L", "DEF-upper_arm.L.001", 0.14, 0, -0.01, "elbow_l"},
    {"DEF-forearm.L.001", "DEF-forearm.L", 0.13, 0, 0, "forearm_roll_l"},
    {"DEF-hand.L", "DEF-forearm.L.001", 0.13, 0, 0, "wrist_l"},
    {"DEF-f_index.01.L", "DEF-hand.L", 0.09, 0.02, 0, "none"},
    {"DEF-thumb.01.L", "DEF-hand.L", 0.03, 0.03, 0, "none"},
    {"DEF-shoulder.R", "DEF-chest", -0.02, -0.01, 0.14, "clavicle_r"},
    {"DEF-upper_arm.R", "DEF-shoulder.R", -0.17, 0.03, -0.01, "shoulder_r"},
    {"DEF-upper_arm.R.001", "DEF-upper_arm.R", -0.14, 0, -0.01, "upper_arm_roll_r"},
    {"DEF-forearm.R", "DEF-upper_arm.R.001", -0.14, 0, -0.01, "elbow_r"},
    {"DEF-forearm.R.001", "DEF-forearm.R", -0.13, 0, 0, "forearm_roll_r"},
    {"DEF-hand.R", "DEF-forearm.R.001", -0.13, 0, 0, "wrist_r"},
    {"DEF-thigh.L", "DEF-pelvis.L", 0.1, 0.01, -0.05, "hip_l"},
    {"DEF-thigh.L.001", "DEF-thigh.L", 0, 0, -0.22, "none"},
    {"DEF-shin.L", "DEF-thigh.L.001", 0, 0, -0.22, "knee_l"},
    {"DEF-shin.L.001", "DEF-shin.L", 0, 0, -0.21, "none"},
    {"DEF-foot.L", "DEF-shin.L.001", 0, 0.02, -0.21, "ankle_l"},
    {"DEF-toe.L", "DEF-foot.L", 0, -0.13, -0.05, "toe_l"},
    {"DEF-thigh.R", "DEF-pelvis.R", -0.1, 0.01, -0.05, "hip_r"},
    {"DEF-thigh.R.001", "DEF-thigh.R", 0, 0, -0.22, "none"},
    {"DEF-shin.R", "DEF-thigh.R.001", 0, 0, -0.22, "knee_r"},
    {"DEF-shin.R.001", "DEF-shin.R", 0, 0, -0.21, "none"},
    {"DEF-foot.R", "DEF-shin.R.001", 0, 0.02, -0.21, "ankle_r"},
    {"DEF-toe.R", "DEF-foot.R", 0, -0.13, -0.05, "toe_r"},
};

// A hand-made Blender rig without prefix, mixing _L and .R suffixes, with a pelvis bone.
const std::vector<RoleJoint> blender_plain = {
    {"root", "", 0, 0, 0, "none"},
    {"pelvis", "root", 0, 0.95, 0, "hips"},
    {"spine", "pelvis", 0, 0.1, 0, "spine"},
    {"spine.001", "spine", 0, 0.12, 0, "spine"},
    {"spine.002", "spine.001", 0, 0.12, 0, "spine"},
    {"chest", "spine.002", 0, 0.13, 0, "chest"},
    {"neck", "chest", 0, 0.15, 0, "neck"},
    {"head", "neck", 0, 0.1, 0, "head"},
    {"shoulder_L", "chest", 0.03, 0.12, 0, "clavicle_l"},
    {"upper_arm_L", "shoulder_L", 0.15, 0, 0, "shoulder_l"},
    {"forearm_L", "upper_arm_L", 0.28, 0, 0, "elbow_l"},
    {"hand_L", "forearm_L", 0.26, 0, 0, "wrist_l"},
    {"shoulder.R", "chest", -0.03, 0.12, 0, "clavicle_r"},
    {"upper_arm.R", "shoulder.R", -0.15, 0, 0, "shoulder_r"},
    {"forearm.R", "upper_arm.R", -0.28, 0, 0, "elbow_r"},
    {"hand.R", "forearm.R", -0.26, 0, 0, "wrist_r"},
    {"thigh_L", "pelvis", 0.09, -0.05, 0, "hip_l"},
    {"shin_L", "thigh_L", 0, -0.43, 0, "knee_l"},
    {"foot_L", "shin_L", 0, -0.42, 0, "ankle_l"},
    {"toe_L", "foot_L", 0, -0.05, 0.13, "toe_l"},
    {"thigh.R", "pelvis", -0.09, -0.05, 0, "hip_r"},
    {"shin.R", "thigh.R", 0, -0.43, 0, "knee_r"},
    {"foot.R", "shin.R", 0, -0.42, 0, "ankle_r"},
    {"toe.R", "foot.R", 0, -0.05, 0.13, "toe_r"},
};

// Unreal's mannequin (centimetres, z-up): twist joints as children of the bone they twist
// with, ik helper bones under the root, three spine joints of which the last is the chest.
const std::vector<RoleJoint> unreal = {
    {"root", "", 0, 0, 0, "none"},
    {"pelvis", "root", 0, 1.1, 96.8, "hips"},
    {"spine_01", "pelvis", 10.8, -0.9, 0, "spine"},
    {"spine_02", "spine_01", 18.9, 3.8, 0, "spine"},
    {"spine_03", "spine_02", 13.4, 0.4, 0, "chest"},
    {"clavicle_l", "spine_03", 11.9, 2.7, 3.8, "clavicle_l"},
    {"upperarm_l", "clavicle_l", 15.8, 0, 0, "shoulder_l"},
    {"upperarm_twist_01_l", "upperarm_l", 0.5, 0, 0, "upper_arm_roll_l"},
    {"lowerarm_l", "upperarm_l", 30.3, 0, 0, "elbow_l"},
    {"lowerarm_twist_01_l", "lowerarm_l", 14, 0, 0, "forearm_roll_l"},
    {"hand_l", "lowerarm_l", 26.9, 0, 0, "wrist_l"},
    {"index_01_l", "hand_l", 12.1, 1.7, 2.1, "none"},
    {"thumb_01_l", "hand_l", 4.8, 2.4, 3.7, "none"},
    {"clavicle_r", "spine_03", 11.9, 2.7, -3.8, "clavicle_r"},
    {"upperarm_r", "clavicle_r", -15.8, 0, 0, "shoulder_r"},
    {"upperarm_twist_01_r", "upperarm_r", -0.5, 0, 0, "upper_arm_roll_r"},
    {"lowerarm_r", "upperarm_r", -30.3, 0, 0, "elbow_r"},
    {"lowerarm_twist_01_r", "lowerarm_r", -14, 0, 0, "forearm_roll_r"},
    {"hand_r", "lowerarm_r", -26.9, 0, 0, "wrist_r"},
    {"neck_01", "spine_03", 16.6, -2.6, 0, "neck"},
    {"head", "neck_01", 9.3, 0.4, 0, "head"},
    {"thigh_l", "pelvis", -1.4, -0.5, 9.0, "hip_l"},
    {"thigh_twist_01_l", "thigh_l", 22, 0, 0, "none"},
    {"calf_l", "thigh_l", -42.6, 0, 0, "knee_l"},
    {"calf_twist_01_l", "calf_l", -20.5, 0, 0, "none"},
    {"foot_l", "calf_l", -40.2, 0, 0, "ankle_l"},
    {"ball_l", "foot_l", -10.4, 16.6, 0.1, "toe_l"},
    {"thigh_r", "pelvis", -1.4, -0.5, -9.0, "hip_r"},
    {"calf_r", "thigh_r", 42.6, 0, 0, "knee_r"},
    {"foot_r", "calf_r", 40.2, 0, 0, "ankle_r"},
    {"ball_r", "foot_r", 10.4, -16.6, -0.1, "toe_r"},
    {"ik_foot_root", "root", 0, 0, 0, "none"},
    {"ik_foot_l", "ik_foot_root", 17, -8, 13, "none"},
    {"ik_hand_root", "root", 0, 0, 0, "none"},
    {"ik_hand_gun", "ik_hand_root", -56, 11, 111, "none"},
    {"ik_hand_l", "ik_hand_gun", 77, 2, -3, "none"},
    // Unreal 5's corrective helpers.
    {"upperarm_correctiveRoot_l", "upperarm_l", 0, 0, 0, "none"},
    {"upperarm_bck_l", "upperarm_correctiveRoot_l", 0, 0, -5, "none"},
    {"clavicle_pec_l", "clavicle_l", 3, 0, 4, "none"},
    {"calf_correctiveRoot_l", "calf_l", 0, 0, 0, "none"},
};

// MotionBuilder / HumanIK: roll joints as children of the limb bone (LeftArmRoll beside
// LeftForeArm), leg rolls without a role.
const std::vector<RoleJoint> humanik = {
    {"Hips", "", 0, 100, 0, "hips"},
    {"Spine", "Hips", 0, 10, 0, "spine"},
    {"Spine1", "Spine", 0, 12, 0, "spine"},
    {"Spine2", "Spine1", 0, 12, 0, "chest"},
    {"Neck", "Spine2", 0, 15, 0, "neck"},
    {"Head", "Neck", 0, 10, 0, "head"},
    {"LeftShoulder", "Spine2", 4, 10, 0, "clavicle_l"},
    {"LeftArm", "LeftShoulder", 13, 0, 0, "shoulder_l"},
    {"LeftArmRoll", "LeftArm", 14, 0, 0, "upper_arm_roll_l"},
    {"LeftForeArm", "LeftArm", 28, 0, 0, "elbow_l"},
    {"LeftForeArmRoll", "LeftForeArm", 13, 0, 0, "forearm_roll_l"},
    {"LeftHand", "LeftForeArm", 26, 0, 0, "wrist_l"},
    {"RightShoulder", "Spine2", -4, 10, 0, "clavicle_r"},
    {"RightArm", "RightShoulder", -13, 0, 0, "shoulder_r"},
    {"RightArmRoll", "RightArm", -14, 0, 0, "upper_arm_roll_r"},
    {"RightForeArm", "RightArm", -28, 0, 0, "elbow_r"},
    {"RightForeArmRoll", "RightForeArm", -13, 0, 0, "forearm_roll_r"},
    {"RightHand", "RightForeArm", -26, 0, 0, "wrist_r"},
    {"LeftUpLeg", "Hips", 9, -5, 0, "hip_l"},
    {"LeftUpLegRoll", "LeftUpLeg", 0, -21, 0, "none"},
    {"LeftLeg", "LeftUpLeg", 0, -42, 0, "knee_l"},
    {"LeftLegRoll", "LeftLeg", 0, -20, 0, "none"},
    {"LeftFoot", "LeftLeg", 0, -40, 0, "ankle_l"},
    {"LeftToeBase", "LeftFoot", 0, -6, 13, "toe_l"},
    {"RightUpLeg", "Hips", -9, -5, 0, "hip_r"},
    {"RightLeg", "RightUpLeg", 0, -42, 0, "knee_r"},
    {"RightFoot", "RightLeg", 0, -40, 0, "ankle_r"},
    {"RightToeBase", "RightFoot", 0, -6, 13, "toe_r"},
};

}  // namespace

BOOST_AUTO_TEST_SUITE(role_detection)

BOOST_AUTO_TEST_CASE(cmu_asf_bvh) { checkRoles(viaBvh(cmu), cmu); }
BOOST_AUTO_TEST_CASE(bvh11_collar_shoulder_elbow_wrist) { checkRoles(viaBvh(bvh11), bvh11); }
BOOST_AUTO_TEST_CASE(pymo_one_spine_joint_no_neck) { checkRoles(viaBvh(pymo), pymo); }
BOOST_AUTO_TEST_CASE(mixamo_namespace_and_end_joints) { checkRoles(viaBvh(mixamo), mixamo); }
BOOST_AUTO_TEST_CASE(rigify_def_bones_and_segments) { checkRoles(detected(rigify), rigify); }
BOOST_AUTO_TEST_CASE(blender_plain_mixed_suffixes) {
  checkRoles(detected(blender_plain), blender_plain);
}
BOOST_AUTO_TEST_CASE(unreal_twist_joints) { checkRoles(detected(unreal), unreal); }
BOOST_AUTO_TEST_CASE(humanik_roll_joints) { checkRoles(detected(humanik), humanik); }

BOOST_AUTO_TEST_CASE(roll_joints_on_the_bone_between_it_and_the_next) {
  // LeftArmRoll between LeftArm and LeftForeArm (on the bone) is still the roll joint.
  const std::vector<RoleJoint> chain = {
      {"Hips", "", 0, 100, 0, "hips"},
      {"Chest", "Hips", 0, 40, 0, "chest"},
      {"Head", "Chest", 0, 25, 0, "head"},
      {"LeftArm", "Chest", 15, 10, 0, "shoulder_l"},
      {"LeftArmRoll", "LeftArm", 14, 0, 0, "upper_arm_roll_l"},
      {"LeftForeArm", "LeftArmRoll", 14, 0, 0, "elbow_l"},
      {"LeftForeArmRoll", "LeftForeArm", 13, 0, 0, "forearm_roll_l"},
      {"LeftHand", "LeftForeArmRoll", 13, 0, 0, "wrist_l"},
      {"RightArm", "Chest", -15, 10, 0, "shoulder_r"},
      {"RightForeArm", "RightArm", -28, 0, 0, "elbow_r"},
      {"RightHand", "RightForeArm", -26, 0, 0, "wrist_r"},
      {"LeftUpLeg", "Hips", 9, -5, 0, "hip_l"},
      {"RightUpLeg", "Hips", -9, -5, 0, "hip_r"},
  };
  checkRoles(detected(chain), chain);
}

BOOST_AUTO_TEST_CASE(roll_joints_off_their_bone_get_no_role) {
  // A "roll" under the hand or on the spine rolls with nothing it could follow.
  const std::vector<RoleJoint> off = {
      {"Hips", "", 0, 100, 0, "hips"},
      {"Spine", "Hips", 0, 20, 0, "spine"},
      {"Chest", "Spine", 0, 20, 0, "chest"},
      {"RightArmRoll", "Chest", -5, 0, 0, "none"},
      {"Neck", "Chest", 0, 15, 0, "neck"},
      {"Head", "Neck", 0, 10, 0, "head"},
      {"LeftArm", "Chest", 15, 10, 0, "shoulder_l"},
      {"LeftForeArm", "LeftArm", 28, 0, 0, "elbow_l"},
      {"LeftHand", "LeftForeArm", 26, 0, 0, "wrist_l"},
      {"LeftArmRoll", "LeftHand", 5, 0, 0, "none"},
      {"LeftForeArmRoll", "LeftHand", 5, 0, 0, "none"},
      {"RightArm", "Chest", -15, 10, 0, "shoulder_r"},
      {"RightForeArm", "RightArm", -28, 0, 0, "elbow_r"},
      {"RightHand", "RightForeArm", -26, 0, 0, "wrist_r"},
      {"LeftUpLeg", "Hips", 9, -5, 0, "hip_l"},
      {"LeftLeg", "LeftUpLeg", 0, -42, 0, "knee_l"},
      {"RightUpLeg", "Hips", -9, -5, 0, "hip_r"},
      {"RightLeg", "RightUpLeg", 0, -42, 0, "knee_r"},
  };
  checkRoles(detected(off), off);
}

BOOST_AUTO_TEST_CASE(shoulder_alone_is_the_upper_arm) {
  // No collar above and no arm below: LeftShoulder -> LeftElbow -> LeftWrist.
  const std::vector<RoleJoint> rig = {
      {"Hips", "", 0, 100, 0, "hips"},
      {"Chest", "Hips", 0, 40, 0, "chest"},
      {"LeftShoulder", "Chest", 18, 10, 0, "shoulder_l"},
      {"LeftElbow", "LeftShoulder", 28, 0, 0, "elbow_l"},
      {"LeftWrist", "LeftElbow", 26, 0, 0, "wrist_l"},
      {"RightShoulder", "Chest", -18, 10, 0, "shoulder_r"},
      {"RightElbow", "RightShoulder", -28, 0, 0, "elbow_r"},
      {"RightWrist", "RightElbow", -26, 0, 0, "wrist_r"},
      {"LeftHip", "Hips", 9, -5, 0, "hip_l"},
      {"RightHip", "Hips", -9, -5, 0, "hip_r"},
  };
  checkRoles(detected(rig), rig);
}

BOOST_AUTO_TEST_CASE(sides_from_words_and_glued_letters) {
  // 3ds Max biped names ("Bip01 L Thigh"), a glued lowercase side ("lhand", "rfoot"), and
  // centre-line words that start with l or r ("lowerback", "lowerneck", "ribcage").
  const std::vector<RoleJoint> rig = {
      {"Bip01 Pelvis", "", 0, 100, 0, "hips"},
      {"lowerback", "Bip01 Pelvis", 0, 12, 0, "spine"},
      {"ribcage", "lowerback", 0, 20, 0, "chest"},
      {"lowerneck", "ribcage", 0, 12, 0, "neck"},
      {"Bip01 Head", "lowerneck", 0, 10, 0, "head"},
      {"Bip01 L Clavicle", "ribcage", 3, 10, 0, "clavicle_l"},
      {"Bip01 L UpperArm", "Bip01 L Clavicle", 15, 0, 0, "shoulder_l"},
      {"Bip01 L Forearm", "Bip01 L UpperArm", 28, 0, 0, "elbow_l"},
      {"lhand", "Bip01 L Forearm", 26, 0, 0, "wrist_l"},
      {"Bip01 R Clavicle", "ribcage", -3, 10, 0, "clavicle_r"},
      {"Bip01 R UpperArm", "Bip01 R Clavicle", -15, 0, 0, "shoulder_r"},
      {"Bip01 R Forearm", "Bip01 R UpperArm", -28, 0, 0, "elbow_r"},
      {"rhand", "Bip01 R Forearm", -26, 0, 0, "wrist_r"},
      {"Bip01 L Thigh", "Bip01 Pelvis", 9, -5, 0, "hip_l"},
      {"Bip01 L Calf", "Bip01 L Thigh", 0, -42, 0, "knee_l"},
      {"lfoot", "Bip01 L Calf", 0, -40, 0, "ankle_l"},
      {"Bip01 L Toe0", "lfoot", 0, -6, 13, "toe_l"},
      {"Bip01 R Thigh", "Bip01 Pelvis", -9, -5, 0, "hip_r"},
      {"Bip01 R Calf", "Bip01 R Thigh", 0, -42, 0, "knee_r"},
      {"rfoot", "Bip01 R Calf", 0, -40, 0, "ankle_r"},
      {"Bip01 R Toe0", "rfoot", 0, -6, 13, "toe_r"},
  };
  checkRoles(detected(rig), rig);
}

BOOST_AUTO_TEST_CASE(unnamed_head_is_the_end_of_the_centre_chain) {
  // Rigify's full spine: spine.003 is where the shoulders meet; .004 and .005 are the neck
  // and .006 the head, though none is named so.
  const std::vector<RoleJoint> rig = {
      {"DEF-spine", "", 0, 0.05, 1.0, "hips"},
      {"DEF-spine.001", "DEF-spine", 0, 0, 0.1, "spine"},
      {"DEF-spine.002", "DEF-spine.001", 0, 0, 0.12, "spine"},
      {"DEF-spine.003", "DEF-spine.002", 0, 0, 0.13, "chest"},
      {"DEF-spine.004", "DEF-spine.003", 0, 0, 0.18, "neck"},
      {"DEF-spine.005", "DEF-spine.004", 0, 0, 0.05, "neck"},
      {"DEF-spine.006", "DEF-spine.005", 0, 0, 0.05, "head"},
      {"DEF-shoulder.L", "DEF-spine.003", 0.02, 0, 0.14, "clavicle_l"},
      {"DEF-upper_arm.L", "DEF-shoulder.L", 0.17, 0, 0, "shoulder_l"},
      {"DEF-shoulder.R", "DEF-spine.003", -0.02, 0, 0.14, "clavicle_r"},
      {"DEF-upper_arm.R", "DEF-shoulder.R", -0.17, 0, 0, "shoulder_r"},
      {"DEF-thigh.L", "DEF-spine", 0.1, 0, -0.05, "hip_l"},
      {"DEF-thigh.R", "DEF-spine", -0.1, 0, -0.05, "hip_r"},
  };
  checkRoles(detected(rig), rig);
}

BOOST_AUTO_TEST_CASE(no_limbs_at_all) {
  // A prop or a tail: nothing to read but a root.
  const std::vector<RoleJoint> prop = {
      {"Sword", "", 0, 0, 0, "hips"},
      {"Blade", "Sword", 0, 80, 0, "none"},
  };
  checkRoles(detected(prop), prop);
}

BOOST_AUTO_TEST_CASE(detect_replaces_earlier_roles) {
  Character c = makeCharacter(pymo);
  for (auto& j : c.joints) j.role = SkeletonRole::None;
  c.joints[3].role = SkeletonRole::Neck;  // LeftShoulder, wrongly
  detectRoles(c);
  checkRoles(c, pymo);
}

BOOST_AUTO_TEST_CASE(describe_lists_found_and_missing) {
  const Character c = viaBvh(pymo);
  const std::string text = kiip::retarget::describeRoles(c);
  const std::string expected =
      "roles: 19 of 25 on 19 of 23 joints\n"
      "  hips: Hips\n"
      "  chest: Spine\n"
      "  head: Head\n"
      "  clavicle_l: LeftShoulder\n"
      "  shoulder_l: LeftArm\n"
      "  elbow_l: LeftForeArm\n"
      "  wrist_l: LeftHand\n"
      "  clavicle_r: RightShoulder\n"
      "  shoulder_r: RightArm\n"
      "  elbow_r: RightForeArm\n"
      "  wrist_r: RightHand\n"
      "  hip_l: LeftUpLeg\n"
      "  knee_l: LeftLeg\n"
      "  ankle_l: LeftFoot\n"
      "  toe_l: LeftToeBase\n"
      "  hip_r: RightUpLeg\n"
      "  knee_r: RightLeg\n"
      "  ankle_r: RightFoot\n"
      "  toe_r: RightToeBase\n"
      "missing: spine, neck, upper_arm_roll_l, forearm_roll_l, upper_arm_roll_r, "
      "forearm_roll_r\n";
  BOOST_TEST(text == expected);

  const std::string chains = kiip::retarget::describeRoles(viaBvh(bvh11));
  BOOST_TEST(chains.find("  spine: lowerback, Chest\n") != std::string::npos);
  BOOST_TEST(chains.find("  neck: lowerneck, Neck\n") != std::string::npos);

  Character none = makeCharacter(pymo);
  BOOST_TEST(kiip::retarget::describeRoles(none).substr(0, 34) ==
             "roles: 0 of 25 on 0 of 23 joints\nm");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(role_detection_more)

BOOST_AUTO_TEST_CASE(daz_genesis_bend_and_twist) {
  // DAZ Genesis 8 (centimetres): "hip" is the root; pelvis carries only the legs, beside
  // the abdomen, so the hips are "hip". Bend halves are the bones, Twist halves the rolls.
  const std::vector<RoleJoint> daz = {
      {"hip", "", 0, 105, 0, "hips"},
      {"pelvis", "hip", 0, -1.5, 0, "none"},
      {"lThighBend", "pelvis", 7.6, -8.3, -0.4, "hip_l"},
      {"lThighTwist", "lThighBend", 0, -20.7, 0, "none"},
      {"lShin", "lThighTwist", 0, -24.5, 0.7, "knee_l"},
      {"lFoot", "lShin", 0, -43.7, -3.1, "ankle_l"},
      {"lMetatarsals", "lFoot", 0, -5.4, 2.5, "none"},
      {"lToe", "lFoot", 0, -7.2, 13.5, "toe_l"},
      {"rThighBend", "pelvis", -7.6, -8.3, -0.4, "hip_r"},
      {"rThighTwist", "rThighBend", 0, -20.7, 0, "none"},
      {"rShin", "rThighTwist", 0, -24.5, 0.7, "knee_r"},
      {"rFoot", "rShin", 0, -43.7, -3.1, "ankle_r"},
      {"rToe", "rFoot", 0, -7.2, 13.5, "toe_r"},
      {"abdomenLower", "hip", 0, 1.2, 0, "spine"},
      {"abdomenUpper", "abdomenLower", 0, 7.4, 0.9, "spine"},
      {"chestLower", "abdomenUpper", 0, 8.8, -0.1, "spine"},
      {"chestUpper", "chestLower", 0, 11.6, -1.8, "chest"},
      {"neckLower", "chestUpper", 0, 14.6, -2.4, "neck"},
      {"neckUpper", "neckLower", 0, 4.3, 1.3, "neck"},
      {"head", "neckUpper", 0, 5.4, 0.2, "head"},
      {"lCollar", "chestUpper", 3.4, 11.3, -3.3, "clavicle_l"},
      {"lShldrBend", "lCollar", 12.2, 1.4, 0.7, "shoulder_l"},
      {"lShldrTwist", "lShldrBend", 13.4, -0.6, -0.3, "upper_arm_roll_l"},
      {"lForearmBend", "lShldrTwist", 14.1, -0.8, 0.4, "elbow_l"},
      {"lForearmTwist", "lForearmBend", 12.5, 0, 0.3, "forearm_roll_l"},
      {"lHand", "lForearmTwist", 12.4, -0.2, 0.4, "wrist_l"},
      {"lIndex1", "lHand", 8.1, 0.4, 2.4, "none"},
      {"rCollar", "chestUpper", -3.4, 11.3, -3.3, "clavicle_r"},
      {"rShldrBend", "rCollar", -12.2, 1.4, 0.7, "shoulder_r"},
      {"rShldrTwist", "rShldrBend", -13.4, -0.6, -0.3, "upper_arm_roll_r"},
      {"rForearmBend", "rShldrTwist", -14.1, -0.8, 0.4, "elbow_r"},
      {"rForearmTwist", "rForearmBend", -12.5, 0, 0.3, "forearm_roll_r"},
      {"rHand", "rForearmTwist", -12.4, -0.2, 0.4, "wrist_r"},
  };
  checkRoles(detected(daz), daz);
}

BOOST_AUTO_TEST_CASE(poser_bvh) {
  // Poser's BVH export: hip, abdomen, chest, lCollar, lShldr ("shoulder" below a collar).
  const std::vector<RoleJoint> poser = {
      {"hip", "", 0, 40, 0, "hips"},
      {"abdomen", "hip", 0, 2.1, -0.1, "spine"},
      {"chest", "abdomen", 0, 4.8, 0.3, "chest"},
      {"neck", "chest", 0, 5.7, -0.6, "neck"},
      {"head", "neck", 0, 1.6, 0.3, "head"},
      {"lCollar", "chest", 0.6, 4.6, -0.4, "clavicle_l"},
      {"lShldr", "lCollar", 3.1, 0, 0, "shoulder_l"},
      {"lForeArm", "lShldr", 5.6, 0, 0, "elbow_l"},
      {"lHand", "lForeArm", 4.8, 0, 0, "wrist_l"},
      {"rCollar", "chest", -0.6, 4.6, -0.4, "clavicle_r"},
      {"rShldr", "rCollar", -3.1, 0, 0, "shoulder_r"},
      {"rForeArm", "rShldr", -5.6, 0, 0, "elbow_r"},
      {"rHand", "rForeArm", -4.8, 0, 0, "wrist_r"},
      {"lButtock", "hip", 0.9, -0.3, 0, "none"},
      {"lThigh", "lButtock", 0.5, -1.6, 0, "hip_l"},
      {"lShin", "lThigh", 0, -8.3, 0, "knee_l"},
      {"lFoot", "lShin", 0, -8.2, -0.4, "ankle_l"},
      {"rButtock", "hip", -0.9, -0.3, 0, "none"},
      {"rThigh", "rButtock", -0.5, -1.6, 0, "hip_r"},
      {"rShin", "rThigh", 0, -8.3, 0, "knee_r"},
      {"rFoot", "rShin", 0, -8.2, -0.4, "ankle_r"},
  };
  checkRoles(viaBvh(poser), poser);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(role_detection_prefixes)

BOOST_AUTO_TEST_CASE(motionbuilder_character_prefix) {
  // MotionBuilder names every bone after its character ("Character1_"); the prefix is read
  // as the rig's name once the whole name means nothing.
  const std::vector<RoleJoint> rig = {
      {"Character1_Reference", "", 0, 0, 0, "none"},
      {"Character1_Hips", "Character1_Reference", 0, 100, 0, "hips"},
      {"Character1_Spine", "Character1_Hips", 0, 10, 0, "spine"},
      {"Character1_Spine1", "Character1_Spine", 0, 12, 0, "chest"},
      {"Character1_Neck", "Character1_Spine1", 0, 15, 0, "neck"},
      {"Character1_Head", "Character1_Neck", 0, 10, 0, "head"},
      {"Character1_LeftShoulder", "Character1_Spine1", 4, 10, 0, "clavicle_l"},
      {"Character1_LeftArm", "Character1_LeftShoulder", 13, 0, 0, "shoulder_l"},
      {"Character1_LeftForeArm", "Character1_LeftArm", 28, 0, 0, "elbow_l"},
      {"Character1_LeftHand", "Character1_LeftForeArm", 26, 0, 0, "wrist_l"},
      {"Character1_RightShoulder", "Character1_Spine1", -4, 10, 0, "clavicle_r"},
      {"Character1_RightArm", "Character1_RightShoulder", -13, 0, 0, "shoulder_r"},
      {"Character1_RightForeArm", "Character1_RightArm", -28, 0, 0, "elbow_r"},
      {"Character1_RightHand", "Character1_RightForeArm", -26, 0, 0, "wrist_r"},
      {"Character1_LeftUpLeg", "Character1_Hips", 9, -5, 0, "hip_l"},
      {"Character1_LeftLeg", "Character1_LeftUpLeg", 0, -42, 0, "knee_l"},
      {"Character1_LeftFoot", "Character1_LeftLeg", 0, -40, 0, "ankle_l"},
      {"Character1_LeftToeBase", "Character1_LeftFoot", 0, -6, 13, "toe_l"},
      {"Character1_RightUpLeg", "Character1_Hips", -9, -5, 0, "hip_r"},
      {"Character1_RightLeg", "Character1_RightUpLeg", 0, -42, 0, "knee_r"},
      {"Character1_RightFoot", "Character1_RightLeg", 0, -40, 0, "ankle_r"},
      {"Character1_RightToeBase", "Character1_RightFoot", 0, -6, 13, "toe_r"},
  };
  checkRoles(viaBvh(rig), rig);
}

BOOST_AUTO_TEST_SUITE_END()
