// SPDX-License-Identifier: MIT
// The BVH reader's machinery behind kiip::io::parseBvh: the hierarchy (joints, End Sites,
// OFFSET and CHANNELS) on its own stack, the motion header, and the motion table, all read
// through the shared TokenCursor. Errors name "file:line", are built only on failure and
// return through a ParseError (parse_error.hpp), so both public forms share this parser.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kiip/io/bvh/file.hpp"
#include "kiip/io/detail/parse_error.hpp"
#include "kiip/io/detail/text_parse.hpp"

namespace kiip::io::detail {

inline bool bvhChannelFromName(std::string_view s, BvhChannel& c) noexcept {
  for (int n = 0; n < 6; ++n)
    if (equalsIgnoringCase(s, bvhChannelName(static_cast<BvhChannel>(n)))) {
      c = static_cast<BvhChannel>(n);
      return true;
    }
  return false;
}

/// One parse of one text; see parseBvh for what it accepts. Use:
/// BvhParser(text, name, error).run(file). Every step returns false at the first error,
/// recorded in `error`, and the steps after it do not run.
class BvhParser {
 public:
  BvhParser(std::string_view text, std::string_view name, ParseError& error) noexcept
      : lex_(text), name_(name), error_(error) {}

  [[nodiscard]] bool run(BvhFile& out) {
    if (!keyword("HIERARCHY") || !keyword("ROOT") || !hierarchy() || !motionHeader() || !motion())
      return false;
    out = std::move(file_);
    return true;
  }

 private:
  /// A joint whose '}' has not come yet.
  struct Open {
    std::size_t joint;
    std::size_t line;  ///< where it was opened, for "unexpected end of file" messages
    bool hasOffset;
  };

  // --- tokens ---------------------------------------------------------------------------

  /// Reads the next token or fails with "unexpected end of file: expected <what>".
  [[nodiscard]] bool expectToken(std::string_view what) {
    if (!lex_.next(token_))
      return error_.at(name_, lex_.line(), "unexpected end of file: expected ", what);
    return true;
  }
  /// The next token, which must be `kw` (in any case).
  [[nodiscard]] bool keyword(std::string_view kw) {
    if (!lex_.next(token_))
      return error_.at(name_, lex_.line(), "unexpected end of file: expected '", kw, '\'');
    if (!equalsIgnoringCase(token_, kw))
      return error_.at(name_, lex_.tokenLine(), "expected '", kw, "', found ",
                       detail::quoted(token_));
    return true;
  }
  /// The next token as a finite number, into `v`.
  [[nodiscard]] bool number(std::string_view what, double& v) {
    if (!expectToken(what)) return false;
    if (!parseDouble(token_, v) || !std::isfinite(v))
      return error_.at(name_, lex_.tokenLine(), "expected ", what, " (a finite number), found ",
                       detail::quoted(token_));
    return true;
  }
  /// The rest of the line, with a '{' at its end cut off; `brace` says whether there was one.
  std::string_view restBeforeBrace(bool& brace) {
    std::string_view rest = lex_.restOfLine();
    brace = !rest.empty() && rest.back() == '{';
    if (brace) rest = trim(rest.substr(0, rest.size() - 1));
    return rest;
  }

  // --- the hierarchy --------------------------------------------------------------------

  /// After ROOT or JOINT: the name (the rest of the line) and the opening brace.
  [[nodiscard]] bool open(std::string_view kind, int parent) {
    const std::size_t at = lex_.tokenLine();
    const std::size_t name_line = lex_.line();
    bool brace = false;
    const std::string_view joint_name = restBeforeBrace(brace);
    if (joint_name.empty()) return error_.at(name_, name_line, kind, " without a name");
    if (!brace && !keyword("{")) return false;
    BvhJoint joint;
    joint.name = std::string(joint_name);
    joint.parent = parent;
    file_.joints.push_back(std::move(joint));
    open_.push_back({file_.joints.size() - 1, at, false});
    return true;
  }

  [[nodiscard]] bool hierarchy() {
    if (!open("ROOT", -1)) return false;
    while (!open_.empty()) {
      if (!lex_.next(token_)) {
        const Open& o = open_.back();
        return error_.at(name_, lex_.line(), "unexpected end of file inside joint '",
                         file_.joints[o.joint].name, "' (opened on line ", o.line, ")");
      }
      if (!item()) return false;
    }
    return true;
  }

  /// One item inside the innermost open joint, starting at `token_`.
  [[nodiscard]] bool item() {
    Open& o = open_.back();
    BvhJoint& joint = file_.joints[o.joint];
    const std::size_t at = lex_.tokenLine();
    if (equalsIgnoringCase(token_, "OFFSET")) {
      if (o.hasOffset) return error_.at(name_, at, "a second OFFSET in joint '", joint.name, '\'');
      for (int a = 0; a < 3; ++a)
        if (!number("an OFFSET coordinate", joint.offset[a])) return false;
      o.hasOffset = true;
    } else if (equalsIgnoringCase(token_, "CHANNELS")) {
      if (!joint.channels.empty())
        return error_.at(name_, at, "a second CHANNELS line in joint '", joint.name, '\'');
      return channels(joint);
    } else if (equalsIgnoringCase(token_, "JOINT")) {
      if (!o.hasOffset)
        return error_.at(name_, at, "joint '", joint.name, "' has no OFFSET before its children");
      return open("JOINT", static_cast<int>(o.joint));  // invalidates `o` and `joint`
    } else if (equalsIgnoringCase(token_, "End")) {
      return endSite(joint, at);
    } else if (token_ == "}") {
      if (!o.hasOffset) return error_.at(name_, at, "joint '", joint.name, "' has no OFFSET");
      open_.pop_back();
    } else if (equalsIgnoringCase(token_, "ROOT") || equalsIgnoringCase(token_, "MOTION")) {
      return error_.at(name_, at, detail::quoted(token_), " inside joint '", joint.name,
                       "': a '}' is missing");
    } else {
      return error_.at(name_, at, "expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint '",
                       joint.name, "', found ", detail::quoted(token_));
    }
    return true;
  }

  /// "CHANNELS n name...", after the keyword.
  [[nodiscard]] bool channels(BvhJoint& joint) {
    if (!expectToken("the channel count")) return false;
    std::uint64_t count = 0;
    if (!parseCount(token_, count))
      return error_.at(name_, lex_.tokenLine(), "expected the channel count, found ",
                       detail::quoted(token_));
    joint.channels.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(count, 6)));
    for (std::uint64_t c = 0; c < count; ++c) {
      if (!lex_.next(token_))
        return error_.at(name_, lex_.line(), "unexpected end of file: CHANNELS ", count,
                         " lists only ", c, " channels");
      BvhChannel channel{};
      if (!bvhChannelFromName(token_, channel))
        return error_.at(name_, lex_.tokenLine(), "CHANNELS ", count, " lists only ", c,
                         " channel names, then ", detail::quoted(token_),
                         " (expected Xposition ... Zrotation)");
      joint.channels.push_back(channel);
    }
    return true;
  }

  /// "End Site { OFFSET x y z }", after "End".
  [[nodiscard]] bool endSite(BvhJoint& joint, std::size_t at) {
    bool brace = false;
    const std::string_view rest = restBeforeBrace(brace);
    if (rest.size() < 4 || !equalsIgnoringCase(rest.substr(0, 4), "Site"))
      return error_.at(name_, at, "expected 'End Site', found 'End ", rest, '\'');
    if (joint.endSite)
      return error_.at(name_, at, "a second End Site in joint '", joint.name, '\'');
    if ((!brace && !keyword("{")) || !keyword("OFFSET")) return false;
    for (int a = 0; a < 3; ++a)
      if (!number("an End Site OFFSET coordinate", joint.endOffset[a])) return false;
    if (!keyword("}")) return false;
    joint.endSite = true;
    return true;
  }

  // --- the motion section ---------------------------------------------------------------

  /// "Key: value" also written "Key:value", "Key : value" or "Key value": the value token.
  /// `key` is the key without its colon; `expected` names the whole key in messages.
  [[nodiscard]] bool keyedValue(std::string_view key, std::string_view expected,
                                std::string_view found_prefix, std::string_view what,
                                std::string_view& value) {
    const std::size_t n = key.size() + 1;
    if (token_.size() > n && equalsIgnoringCase(token_.substr(0, key.size()), key) &&
        token_[key.size()] == ':') {
      value = token_.substr(n);
      return true;
    }
    if (!(token_.size() == n && equalsIgnoringCase(token_.substr(0, key.size()), key) &&
          token_[key.size()] == ':') &&
        !equalsIgnoringCase(token_, key)) {
      if (found_prefix.empty())
        return error_.at(name_, lex_.tokenLine(), "expected '", expected, "', found ",
                         detail::quoted(token_));
      return error_.at(name_, lex_.tokenLine(), "expected '", expected, "', found '", found_prefix,
                       token_, '\'');
    }
    if (!expectToken(what)) return false;
    if (token_ == ":" && !expectToken(what)) return false;
    value = token_;
    return true;
  }

  /// MOTION, "Frames: N", "Frame Time: t": sets the frame count (checked against the bytes
  /// left) and the frame time.
  [[nodiscard]] bool motionHeader() {
    if (!expectToken("'MOTION'")) return false;
    if (equalsIgnoringCase(token_, "ROOT"))
      return error_.at(name_, lex_.tokenLine(),
                       "a second ROOT: files with several hierarchies are not supported");
    if (!equalsIgnoringCase(token_, "MOTION"))
      return error_.at(name_, lex_.tokenLine(), "expected 'MOTION' after the hierarchy, found ",
                       detail::quoted(token_));

    if (!expectToken("'Frames:'")) return false;
    frames_line_ = lex_.tokenLine();
    std::string_view value;
    if (!keyedValue("Frames", "Frames:", {}, "the frame count", value)) return false;
    std::uint64_t frames = 0;
    if (!parseCount(value, frames))
      return error_.at(name_, lex_.tokenLine(), "expected the frame count, found ",
                       detail::quoted(value));

    if (!keyword("Frame") || !expectToken("'Time:'") ||
        !keyedValue("Time", "Frame Time:", "Frame ", "the frame time", value))
      return false;
    if (!parseDouble(value, file_.frameTime) || !std::isfinite(file_.frameTime) ||
        file_.frameTime < 0.0)
      return error_.at(name_, lex_.tokenLine(), "expected the frame time in seconds (>= 0), found ",
                       detail::quoted(value));
    const std::size_t time_line = lex_.line();
    if (const std::string_view rest = lex_.restOfLine(); !rest.empty())
      return error_.at(name_, time_line, "unexpected ", detail::quoted(rest),
                       " after the frame time");

    const std::size_t channels = file_.channelCount();
    // With no channels, frames would be blank lines that nothing bounds; such a file is
    // degenerate, and a huge count would later make the writer emit gigabytes.
    if (channels == 0 && frames > 0)
      return error_.at(name_, frames_line_, "'Frames: ", frames,
                       "' but the hierarchy has no channels");
    // Every value takes at least two bytes ("0 "), so the rest of the text bounds the frames.
    if (channels > 0 && frames > lex_.remaining() / (2 * channels) + 1)
      return error_.at(name_, frames_line_, "Frames: ", frames, " needs ", frames, " x ", channels,
                       " values but the motion section has only ", lex_.remaining(), " bytes");
    file_.frames = static_cast<std::size_t>(frames);
    return true;
  }

  /// Exactly `frames` non-blank lines of exactly channelCount() finite numbers.
  [[nodiscard]] bool motion() {
    const std::size_t channels = file_.channelCount();
    file_.values.reserve(file_.frames * channels);
    std::size_t read = 0;
    std::string_view line;
    while (lex_.nextLine(line)) {
      std::string_view rest = line;
      std::string_view cell;
      if (!nextWord(rest, cell)) continue;  // a blank line
      const std::size_t at = lex_.line();
      if (read == file_.frames)
        return error_.at(name_, at, "more motion lines than 'Frames: ", file_.frames, '\'');
      std::size_t found = 0;
      do {
        if (found == channels)
          return error_.at(name_, at, "expected ", channels, " channel values, found more");
        double v = 0.0;
        if (!parseDouble(cell, v) || !std::isfinite(v))
          return error_.at(name_, at, "value ", found + 1, ": expected a finite number, found ",
                           detail::quoted(cell));
        file_.values.push_back(v);
        ++found;
      } while (nextWord(rest, cell));
      if (found < channels)
        return error_.at(name_, at, "expected ", channels, " channel values, found ", found);
      ++read;
    }
    if (read != file_.frames)
      return error_.at(name_, frames_line_, "'Frames: ", file_.frames, "' but the file has ", read,
                       " motion lines");
    return true;
  }

  TokenCursor lex_;
  std::string_view name_;
  std::string_view token_;
  ParseError& error_;
  BvhFile file_;
  std::vector<Open> open_;
  std::size_t frames_line_ = 0;
};

}  // namespace kiip::io::detail
