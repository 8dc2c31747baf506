// SPDX-License-Identifier: MIT
// Reading BVH: parseBvh turns the text of a file into a BvhFile (the rules it accepts and
// the errors it gives are listed below), readBvh does the same for a path; tryParseBvh and
// tryReadBvh are their noexcept Status forms. The machinery is in io/detail/bvh_parser.hpp.
#pragma once

#include <string>
#include <string_view>

#include "kiip/core/status.hpp"
#include "kiip/io/bvh/file.hpp"
#include "kiip/io/detail/bvh_parser.hpp"
#include "kiip/io/detail/parse_error.hpp"
#include "kiip/io/detail/text_file.hpp"

namespace kiip::io {

/// Parses the text of a BVH file.
///
/// Accepts: one ROOT; JOINT and End Site nesting to any depth (the parser keeps its own
/// stack, so deep hostile input cannot overflow the call stack); OFFSET and CHANNELS in
/// either order; any number of channels per joint, position channels anywhere among them,
/// any rotation order (repeated axes too); keywords in any case; tabs, blank lines, LF,
/// CRLF, CR or mixed line endings; a joint name that is the rest of its line (names are
/// kept as written, even with ':' or blanks; see sanitizeBvhNames before encoding);
/// "Frames: N" / "Frame Time: t" with or without a blank after the colon.
/// The motion section must hold exactly `Frames` lines (blank lines aside) of exactly
/// channelCount() numbers each: a mismatch in either direction is an error, because a
/// frame count the data does not back is a truncated or corrupt file.
///
/// \param text  the whole file
/// \param name  used in error messages: "name:line: ..."
/// Errors: kiip::fail("name:line: ..."); tryParseBvh returns them as a Status instead.
/// Allocation is bounded by the size of `text` (a huge `Frames:` without the data to back
/// it is rejected before anything is reserved).
///
/// **Example**
/// \code
/// kiip::io::BvhFile walk = kiip::io::readBvh("walk.bvh");
/// auto world_T_joint = kiip::io::bvhWorldTransforms(walk, 0);
/// \endcode
inline BvhFile parseBvh(std::string_view text, std::string_view name = "<memory>") {
  return detail::valueOrFail(BvhFile(), [&](detail::ParseError& error, BvhFile& file) {
    return detail::BvhParser(text, name, error).run(file);
  });
}

/// parseBvh without exceptions: Ok with the file in `out`, or InvalidInput with parseBvh's
/// message (cut to Status::kCapacity - 1 characters) and `out` unchanged. Works the same
/// with -fno-exceptions (docs/errors.md).
[[nodiscard]] inline Status tryParseBvh(BvhFile& out, std::string_view text,
                                        std::string_view name = "<memory>") noexcept {
  return detail::statusOf(out, [&](detail::ParseError& error, BvhFile& file) {
    return detail::BvhParser(text, name, error).run(file);
  });
}

namespace detail {
inline bool readBvh(ParseError& error, BvhFile& file, const std::string& path) {
  std::string text;
  return readTextFile(error, text, path) && BvhParser(text, path, error).run(file);
}
}  // namespace detail

/// Reads a BVH file; see parseBvh. Errors name the path.
inline BvhFile readBvh(const std::string& path) {
  return detail::valueOrFail(BvhFile(), [&](detail::ParseError& error, BvhFile& file) {
    return detail::readBvh(error, file, path);
  });
}

/// readBvh without exceptions, as tryParseBvh (ReaderFailed when the file cannot be read).
[[nodiscard]] inline Status tryReadBvh(BvhFile& out, const std::string& path) noexcept {
  return detail::statusOf(out, [&](detail::ParseError& error, BvhFile& file) {
    return detail::readBvh(error, file, path);
  });
}

}  // namespace kiip::io
