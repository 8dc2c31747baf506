// SPDX-License-Identifier: MIT
// Writing BVH: encodeBvh turns a BvhFile into the text importers (three.js, Blender,
// MotionBuilder) read, writeBvh saves it. The machinery is in io/detail/bvh_encoder.hpp.
#pragma once

#include <string>

#include "kiip/io/bvh/file.hpp"
#include "kiip/io/detail/bvh_encoder.hpp"
#include "kiip/io/detail/text_file.hpp"

namespace kiip::io {


/// BVH text for `file`, in the form importers actually read:
/// - one item per line, a tab per nesting level (at most 32), LF line endings, numbers in shortest round-trip
///   form;
/// - joints depth first (children in index order), so motion columns follow the hierarchy;
/// - ROOT OFFSET 0 0 0, the root's offset folded into its three position channels;
/// - position channels first (all three, on the root and on any joint that had one), then
///   exactly three rotation channels on every joint: a joint's own order when it had one
///   rotation per axis (values copied unchanged), otherwise ZXY holding the same rotation
///   (a joint without rotation channels gets zeros);
/// - an End Site on every leaf: its own, or one along the leaf's offset (of the average bone
///   length, straight up, when the offset is zero);
/// - "Frames: N" equal to the number of motion lines and "Frame Time: t".
/// parseBvh(encodeBvh(f)) therefore has the same forward kinematics as f (up to rounding in
/// the folded root position and re-expressed rotations), and encodeBvh is idempotent on
/// its own output.
/// Errors (kiip::fail): a broken invariant (no joints, a second root, a parent after its
/// child, values not frames * channels), a non-finite value, offset or frame time, and a
/// name that is not isValidBvhName or is not unique (sanitizeBvhNames fixes both).
/// Writing is set-up/export code: it allocates the output (once, with a reserve) and a few
/// per-joint tables, and writes every number with std::to_chars (docs/performance.md).
inline std::string encodeBvh(const BvhFile& file) {
  detail::checkBvhForWriting(file);
  return detail::BvhEncoder(file).encode();
}

/// Writes `file` to `path`; see encodeBvh.
inline void writeBvh(const std::string& path, const BvhFile& file) {
  detail::writeTextFile(path, encodeBvh(file));
}

}  // namespace kiip::io
