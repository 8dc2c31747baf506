// SPDX-License-Identifier: MIT
// BVH (Biovision hierarchy) read and write for any skeleton: the joint tree with offsets and
// channel orders, the motion table, forward kinematics, and a builder that writes solved or
// retargeted animation in the form importers (three.js, Blender) actually read.
// One header per job under io/bvh/: file.hpp (the data), kinematics.hpp, names.hpp,
// read.hpp, write.hpp, builder.hpp; include this one for all of them.
#pragma once

#include "kiip/io/bvh/builder.hpp"
#include "kiip/io/bvh/file.hpp"
#include "kiip/io/bvh/kinematics.hpp"
#include "kiip/io/bvh/names.hpp"
#include "kiip/io/bvh/read.hpp"
#include "kiip/io/bvh/write.hpp"
