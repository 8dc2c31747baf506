// SPDX-License-Identifier: MIT
// BVH joint names that every importer takes (three.js binds tracks by "name.property"):
// the check the writer applies and the sanitiser that makes any name pass it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "kiip/io/bvh/file.hpp"
#include "kiip/io/detail/text_parse.hpp"

namespace kiip::io {


/// True for names three.js, Blender and MotionBuilder all take: letters, digits, '_' and
/// '-' only (three.js binds tracks by "name.property", so '.', ':' or a blank break it),
/// and not "ENDSITE" (three.js's name for End Site bones).
inline bool isValidBvhName(std::string_view name) noexcept {
  if (name.empty() || name == "ENDSITE") return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

/// `name` made valid for isValidBvhName: every other character becomes '_'
/// ("mixamorig:Hips" -> "mixamorig_Hips"); an empty name becomes "joint".
inline std::string sanitizeBvhName(std::string_view name) {
  std::string out(name);
  for (char& c : out) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) c = '_';
  }
  if (out.empty()) out = "joint";
  if (out == "ENDSITE") out += '_';
  return out;
}

/// Sanitises every joint name and makes them unique by appending _2, _3, ... to repeats.
inline void sanitizeBvhNames(BvhFile& file) {
  for (std::size_t j = 0; j < file.joints.size(); ++j) {
    const std::string base = sanitizeBvhName(file.joints[j].name);
    std::string name = base;
    for (int n = 2;; ++n) {
      bool taken = false;
      for (std::size_t k = 0; k < j && !taken; ++k) taken = file.joints[k].name == name;
      if (!taken) break;
      name = base;
      name += '_';
      detail::appendNumber(name, static_cast<std::size_t>(n));
    }
    file.joints[j].name = std::move(name);
  }
}

}  // namespace kiip::io
