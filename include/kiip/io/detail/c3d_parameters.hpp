// SPDX-License-Identifier: MIT
// The C3D parameter section: groups and parameters of every type and dimension, parsed
// from an untrusted byte range by following the next-offset chain, with every length
// checked against the section so that a hostile file can neither crash nor over-allocate.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kiip/io/detail/c3d_bytes.hpp"

namespace kiip::io {

/// A parameter's element type, as stored in its type byte.
enum class C3dType : std::int8_t { Char = -1, Byte = 1, Int16 = 2, Float = 4 };

/// One group record: a negative id in the file, stored here as its absolute value.
struct C3dGroup {
  int id = 0;
  std::string name;  ///< trimmed
  std::string description;
  bool locked = false;  ///< negative name length in the file
};

/// One parameter record, decoded to host values. Exactly one of `bytes` (Char, Byte),
/// `ints` (Int16) or `floats` (Float) holds the data, in the file's order (first
/// dimension fastest).
struct C3dParameter {
  int group_id = 0;
  std::string group;  ///< the group's name, filled in once every group is known
  std::string name;   ///< trimmed
  std::string description;
  bool locked = false;
  C3dType type = C3dType::Char;
  std::vector<int> dimensions;  ///< empty for a scalar
  std::vector<std::uint8_t> bytes;
  std::vector<std::int16_t> ints;
  std::vector<float> floats;

  /// Number of elements (1 for a scalar, the product of the dimensions otherwise).
  [[nodiscard]] std::size_t size() const noexcept {
    switch (type) {
      case C3dType::Char:
      case C3dType::Byte: return bytes.size();
      case C3dType::Int16: return ints.size();
      case C3dType::Float: return floats.size();
    }
    return 0;
  }

  /// Element i as a number whatever the numeric type; nullopt for Char or out of range.
  [[nodiscard]] std::optional<double> number(std::size_t i = 0) const noexcept {
    switch (type) {
      case C3dType::Char: return std::nullopt;
      case C3dType::Byte:
        if (i < bytes.size()) return static_cast<double>(bytes[i]);
        return std::nullopt;
      case C3dType::Int16:
        if (i < ints.size()) return static_cast<double>(ints[i]);
        return std::nullopt;
      case C3dType::Float:
        if (i < floats.size()) return static_cast<double>(floats[i]);
        return std::nullopt;
    }
    return std::nullopt;
  }

  /// A count-like value: int16 read as unsigned (C3D counts such as POINT:USED and
  /// DATA_START run to 65535), a float or byte taken as is when it is a whole number.
  [[nodiscard]] std::optional<std::uint32_t> count(std::size_t i = 0) const noexcept {
    if (type == C3dType::Int16) {
      if (i < ints.size()) return static_cast<std::uint16_t>(ints[i]);
      return std::nullopt;
    }
    const auto v = number(i);
    if (!v || !(*v >= 0.0) || *v > 4294967295.0 || *v != static_cast<double>(static_cast<std::uint32_t>(*v)))
      return std::nullopt;
    return static_cast<std::uint32_t>(*v);
  }

  /// A Char parameter as strings: the first dimension is the length of each, the rest
  /// count them. Trailing and leading blanks and NULs are trimmed.
  [[nodiscard]] std::vector<std::string> strings() const {
    std::vector<std::string> out;
    if (type != C3dType::Char) return out;
    const std::size_t length = dimensions.empty() ? bytes.size() : static_cast<std::size_t>(dimensions[0]);
    if (length == 0) return out;
    for (std::size_t at = 0; at + length <= bytes.size(); at += length)
      out.push_back(trim(std::string_view(reinterpret_cast<const char*>(bytes.data()) + at, length)));
    return out;
  }

  static std::string trim(std::string_view s) {
    const auto blank = [](char c) { return c == ' ' || c == '\0' || c == '\t' || c == '\r' || c == '\n'; };
    std::size_t b = 0, e = s.size();
    while (b < e && blank(s[b])) ++b;
    while (e > b && blank(s[e - 1])) --e;
    return std::string(s.substr(b, e - b));
  }
};

/// Every group and parameter of a file, looked up by name (ASCII case-insensitive).
struct C3dParameters {
  std::vector<C3dGroup> groups;
  std::vector<C3dParameter> parameters;

  [[nodiscard]] const C3dParameter* find(std::string_view group, std::string_view name) const noexcept {
    for (const auto& p : parameters)
      if (sameName(p.group, group) && sameName(p.name, name)) return &p;
    return nullptr;
  }
  [[nodiscard]] const C3dGroup* findGroup(std::string_view name) const noexcept {
    for (const auto& g : groups)
      if (sameName(g.name, name)) return &g;
    return nullptr;
  }

  static char upper(char c) noexcept { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }
  static std::string upper(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = upper(c);
    return out;
  }
  static bool sameName(std::string_view a, std::string_view b) noexcept {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (upper(a[i]) != upper(b[i])) return false;
    return true;
  }
};

namespace detail {

/// Records a warning; beyond a few dozen a hostile file gets one "more" line instead of
/// a list as long as itself.
inline void warn(std::vector<std::string>& warnings, std::string message) {
  constexpr std::size_t cap = 32;
  if (warnings.size() < cap) warnings.push_back(std::move(message));
  else if (warnings.size() == cap) warnings.emplace_back("(further warnings omitted)");
}

/// Error messages quote record names with detail::quoted (control bytes shown as '?', cut
/// at 40 characters), so that a hostile name cannot break a message's single line.
/// Parses the records in [begin + 4, end): `begin` is the section's first byte (its
/// 4-byte header), `end` the first byte past what the section may use (the 3D data or
/// the end of the file). Rules, each chosen so that real writers' known faults load and
/// everything else fails clearly:
/// - a record whose name length is 0 ends the section, as does next-offset 0;
/// - a next offset that does not move past the offset field itself ends the chain with a
///   warning (some writers mark the end that way); one that points past `end` fails,
///   unless read in the other byte order it lands exactly at the end of the record's
///   description (a writer fault in c3d.org's MIPS samples), which is repaired;
/// - a description whose length byte sits at or past the next record is empty;
/// - a parameter whose data overrun the next record is dropped with a warning; data
///   that overrun the section fail;
/// - an unknown type fails; a record running past the section fails ("truncated");
/// - a group id declared twice fails; a group name declared twice fails when both
///   groups hold parameters, and is a warning otherwise (Vicon Nexus 1.6 writes an
///   empty duplicate PROCESSING group); a parameter repeated in its group keeps its
///   first record (Nexus repeats PROCESSING entries), except that differing repeats in
///   POINT, ANALOG or TRIAL fail; a parameter of an undeclared group is dropped with a
///   warning.
/// Into `out` (empty); false at the first error, recorded in in.error().
inline bool parseParameterSection(const C3dBytes& in, std::size_t begin, std::size_t end,
                                  std::vector<std::string>& warnings, C3dParameters& out) {
  const std::string_view file = in.file();
  ParseError& error = in.error();
  constexpr const char* what = "parameter section";
  std::array<bool, 129> group_seen{};  // checked while parsing, so at most 128 groups exist
  std::size_t pos = begin + 4;
  while (true) {
    if (pos >= end) {
      warn(warnings, "parameter section ends at byte " + std::to_string(pos) +
                         " without a terminating record");
      break;
    }
    std::int8_t name_length = 0, id = 0;
    if (!in.i8(pos, end, what, name_length)) return false;
    if (name_length == 0) break;
    if (!in.i8(pos + 1, end, what, id)) return false;
    const std::size_t length = name_length < 0 ? static_cast<std::size_t>(-name_length)
                                               : static_cast<std::size_t>(name_length);
    if (!in.require(pos + 2, length, end, what)) return false;
    const std::string name = C3dParameter::trim(
        std::string_view(reinterpret_cast<const char*>(in.data()) + pos + 2, length));
    const std::size_t offset_at = pos + 2 + length;
    std::int16_t next = 0;
    if (!in.i16(offset_at, end, what, next)) return false;
    const bool is_group = id < 0;
    if (id == 0)
      return error.at(
          file, 0,
          "parameter record " + detail::quoted(name) + " at byte " + std::to_string(pos) + " has group id 0");

    // The record's content, bounded by the section; where it naturally ends (after its
    // description) is only used to repair a byte-swapped next offset.
    C3dParameter p;
    std::size_t data_at = 0, data_end = 0, count = 0, description_at = offset_at + 2;
    if (!is_group) {
      std::int8_t type = 0;
      if (!in.i8(offset_at + 2, end, what, type)) return false;
      if (type != -1 && type != 1 && type != 2 && type != 4)
        return error.at(file, 0,
                        "parameter " + detail::quoted(name) + " at byte " + std::to_string(pos) +
                            " has unknown type " + std::to_string(type));
      p.type = static_cast<C3dType>(type);
      std::uint8_t dims = 0;
      if (!in.u8(offset_at + 3, end, what, dims) || !in.require(offset_at + 4, dims, end, what))
        return false;
      data_at = offset_at + 4 + dims;
      // Element count, saturated just past what the section could hold, so the product
      // of up to 255 byte-sized dimensions can neither overflow nor over-allocate.
      const std::size_t element = static_cast<std::size_t>(type < 0 ? 1 : type);
      const std::size_t room = (data_at <= end ? end - data_at : 0) / element;
      count = 1;
      for (std::size_t d = 0; d < dims; ++d) {
        std::uint8_t dim = 0;
        if (!in.u8(offset_at + 4 + d, end, what, dim)) return false;
        p.dimensions.push_back(static_cast<int>(dim));
        count = std::min<std::size_t>(count * dim, room + 1);
      }
      if (count > room)
        return error.at(file, 0,
                        "parameter " + detail::quoted(name) + " at byte " + std::to_string(pos) +
                            " extends past the parameter section (section ends at byte " +
                            std::to_string(end) + ")");
      data_end = data_at + count * element;
      description_at = data_end;
    }
    std::size_t natural_end = description_at;
    if (description_at < end) {
      std::uint8_t n = 0;
      if (!in.u8(description_at, end, what, n)) return false;
      natural_end = std::min<std::size_t>(end, description_at + 1 + n);
    }

    // Where this record ends: the next one, or the section's end for the last.
    bool last = next == 0;
    std::size_t record_end = end;
    if (next != 0) {
      const std::int64_t target = static_cast<std::int64_t>(offset_at) + next;
      if (target <= static_cast<std::int64_t>(offset_at) + 1) {
        warn(warnings, "parameter record '" + name + "' at byte " + std::to_string(pos) +
                           " has a backward next offset (" + std::to_string(next) +
                           "); parameter section ends there");
        last = true;
      } else if (target > static_cast<std::int64_t>(end)) {
        // One known writer fault: the offset stored in the other byte order. Accepted
        // only when, so read, it lands exactly where the record's content ends.
        const std::uint8_t* q = in.data() + offset_at;
        const auto swapped = static_cast<std::int16_t>(in.processor() == C3dProcessor::Mips ? (q[0] | (q[1] << 8))
                                                                                           : ((q[0] << 8) | q[1]));
        if (swapped > 1 && offset_at + static_cast<std::size_t>(swapped) == natural_end) {
          warn(warnings, "parameter record '" + name + "' at byte " + std::to_string(pos) +
                             " has its next offset in the wrong byte order; repaired");
          record_end = natural_end;
        } else {
          return error.at(file, 0,
                          "parameter record " + detail::quoted(name) + " at byte " + std::to_string(pos) +
                              " points past the parameter section (next offset " +
                              std::to_string(next) + " at byte " + std::to_string(offset_at) +
                              ", section ends at byte " + std::to_string(end) + ")");
        }
      } else {
        record_end = static_cast<std::size_t>(target);
      }
    }
    // A description whose length byte is at `at`, clipped to this record.
    const auto description = [&](std::size_t at, std::string& text) {
      text.clear();
      if (at >= record_end || at >= end) return true;
      std::uint8_t n = 0;
      if (!in.u8(at, end, what, n)) return false;
      const std::size_t avail = record_end - (at + 1);
      text = C3dParameter::trim(std::string_view(reinterpret_cast<const char*>(in.data()) + at + 1,
                                                 std::min<std::size_t>(n, avail)));
      return true;
    };
    if (is_group) {
      C3dGroup g;
      g.id = -static_cast<int>(id);
      g.name = name;
      if (group_seen[static_cast<std::size_t>(g.id)]) {
        const auto first = std::find_if(out.groups.begin(), out.groups.end(),
                                        [&](const C3dGroup& x) { return x.id == g.id; });
        return error.at(file, 0,
                        "duplicate group id " + std::to_string(g.id) + " (" + detail::quoted(first->name) +
                            " and " + detail::quoted(name) + ") at byte " + std::to_string(pos));
      }
      group_seen[static_cast<std::size_t>(g.id)] = true;
      g.locked = name_length < 0;
      if (!description(description_at, g.description)) return false;
      out.groups.push_back(std::move(g));
    } else if (data_end > record_end) {
      warn(warnings, "parameter '" + name + "' at byte " + std::to_string(pos) + " overruns the next record; ignored");
    } else {
      p.group_id = id;
      p.name = name;
      p.locked = name_length < 0;
      const std::uint8_t* d = in.data() + data_at;
      switch (p.type) {
        case C3dType::Char:
        case C3dType::Byte: p.bytes.assign(d, d + count); break;
        case C3dType::Int16:
          p.ints.resize(count);
          for (std::size_t i = 0; i < count; ++i) p.ints[i] = loadI16(d + 2 * i, in.processor());
          break;
        case C3dType::Float:
          p.floats.resize(count);
          for (std::size_t i = 0; i < count; ++i) p.floats[i] = static_cast<float>(loadReal(d + 4 * i, in.processor()));
          break;
      }
      if (!description(description_at, p.description)) return false;
      out.parameters.push_back(std::move(p));
    }
    if (last) break;
    pos = record_end;
  }

  // Groups: ids unique; names unique unless all but one of the namesakes are empty.
  std::array<bool, 129> has_parameters{};
  for (const auto& p : out.parameters) has_parameters[static_cast<std::size_t>(p.group_id)] = true;
  const auto holds_parameters = [&](int gid) { return has_parameters[static_cast<std::size_t>(gid)]; };
  for (std::size_t i = 0; i < out.groups.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (C3dParameters::sameName(out.groups[i].name, out.groups[j].name)) {
        if (holds_parameters(out.groups[i].id) && holds_parameters(out.groups[j].id))
          return error.at(file, 0,
                          "duplicate group " + detail::quoted(out.groups[i].name) + " (ids " +
                              std::to_string(out.groups[j].id) + " and " +
                              std::to_string(out.groups[i].id) + ")");
        warn(warnings, "duplicate group '" + out.groups[i].name + "' (ids " +
                           std::to_string(out.groups[j].id) + " and " + std::to_string(out.groups[i].id) +
                           "); the empty one is ignored");
      }
    }
  }
  // Resolve each parameter's group name; drop orphans; refuse duplicates.
  std::vector<C3dParameter> kept;
  kept.reserve(out.parameters.size());
  std::map<std::pair<int, std::string>, std::size_t> seen;  // -> index in kept
  std::size_t duplicates = 0;
  for (auto& p : out.parameters) {
    const auto g = std::find_if(out.groups.begin(), out.groups.end(),
                                [&](const C3dGroup& x) { return x.id == p.group_id; });
    if (g == out.groups.end()) {
      warn(warnings, "parameter '" + p.name + "' belongs to undeclared group id " +
                         std::to_string(p.group_id) + "; ignored");
      continue;
    }
    p.group = g->name;
    const auto [at, inserted] = seen.emplace(std::make_pair(p.group_id, C3dParameters::upper(p.name)), kept.size());
    if (!inserted) {
      const C3dParameter& q = kept[at->second];
      const bool same = q.type == p.type && q.dimensions == p.dimensions && q.bytes == p.bytes && q.ints == p.ints &&
                        q.floats == p.floats;
      const bool interpreted = C3dParameters::sameName(p.group, "POINT") || C3dParameters::sameName(p.group, "ANALOG") ||
                               C3dParameters::sameName(p.group, "TRIAL");
      if (!same && interpreted)
        return error.at(file, 0,
                        "duplicate parameter " + p.group + ":" + p.name + " with different values");
      ++duplicates;
      continue;
    }
    kept.push_back(std::move(p));
  }
  if (duplicates > 0)
    warn(warnings, std::to_string(duplicates) + " repeated parameter records ignored (the first of each is kept)");
  out.parameters = std::move(kept);
  return true;
}

}  // namespace detail
}  // namespace kiip::io
