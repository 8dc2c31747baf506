// SPDX-License-Identifier: MIT
// OSC 1.0 (opensoundcontrol.org, "The Open Sound Control 1.0 Specification", 2002) written
// into and read from a caller's buffer: what `kiip live` speaks on UDP (markers in, VMC out).
// No allocation, no exceptions; a packet that does not fit or does not parse is reported.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <type_traits>

namespace kiip::stream::osc {

/// The OSC time tag that means "immediately" (the spec's special value 1).
inline constexpr std::uint64_t immediately = 1;

namespace detail {
inline constexpr std::size_t padded(std::size_t n) noexcept { return (n + 3) & ~std::size_t(3); }
inline void putBig32(char* at, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) at[i] = static_cast<char>((v >> (24 - 8 * i)) & 0xFF);
}
inline void putBig64(char* at, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) at[i] = static_cast<char>((v >> (56 - 8 * i)) & 0xFF);
}
inline std::uint32_t getBig32(const char* at) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(at[i]);
  return v;
}
inline std::uint64_t getBig64(const char* at) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | static_cast<unsigned char>(at[i]);
  return v;
}
template <class T>
constexpr char typeTag() noexcept {
  if constexpr (std::is_same_v<T, std::int32_t>) return 'i';
  else if constexpr (std::is_same_v<T, float>) return 'f';
  else if constexpr (std::is_same_v<T, double>) return 'd';
  else if constexpr (std::is_same_v<T, std::int64_t>) return 'h';
  else if constexpr (std::is_same_v<T, bool>) return 'T';  // T or F, chosen by value
  else if constexpr (std::is_convertible_v<T, std::string_view>) return 's';
  else static_assert(sizeof(T) == 0, "kiip::stream::osc: an argument must be int32_t, float, "
                                     "double, int64_t, bool or a string");
}
}  // namespace detail

/// Writes OSC messages and (nested) bundles into `buffer`. Every call checks the space left;
/// once something did not fit, ok() is false and the writer writes nothing more.
class Writer {
 public:
  explicit Writer(std::span<char> buffer) noexcept : buffer_(buffer) {}

  /// Starts a bundle: "#bundle", the time tag, then elements until endBundle(). Bundles nest
  /// (up to 8 deep); a bundle inside a bundle is one element of it.
  void beginBundle(std::uint64_t time_tag = immediately) noexcept {
    if (depth_ >= open_.size()) {
      ok_ = false;
      return;
    }
    const std::size_t start = beginElement();
    if (!ok_ || !reserve(16)) return;
    std::memcpy(buffer_.data() + size_, "#bundle", 8);
    detail::putBig64(buffer_.data() + size_ + 8, time_tag);
    size_ += 16;
    open_[depth_++] = start;
  }

  /// Ends the innermost bundle.
  void endBundle() noexcept {
    if (depth_ == 0) {
      ok_ = false;
      return;
    }
    endElement(open_[--depth_]);
  }

  /// One message: the address pattern and its arguments (int32_t 'i', float 'f', double 'd',
  /// int64_t 'h', bool 'T'/'F', strings 's'), e.g.
  /// `message("/VMC/Ext/Bone/Pos", "Hips", px, py, pz, qx, qy, qz, qw)`.
  template <class... Args>
  void message(std::string_view address, const Args&... args) noexcept {
    const std::size_t start = beginElement();
    if (!ok_) return;
    putString(address);
    std::array<char, sizeof...(Args) + 2> tags{};
    tags[0] = ',';
    std::size_t t = 1;
    ((tags[t++] = tagOf(args)), ...);
    putString(std::string_view(tags.data(), sizeof...(Args) + 1));
    (putArgument(args), ...);
    endElement(start);
  }

  [[nodiscard]] bool ok() const noexcept { return ok_ && depth_ == 0; }
  /// Bytes written so far (the whole packet once every bundle is closed).
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::span<const char> packet() const noexcept { return {buffer_.data(), size_}; }
  /// Starts over in the same buffer.
  void clear() noexcept {
    size_ = 0;
    depth_ = 0;
    ok_ = true;
  }

 private:
  bool reserve(std::size_t n) noexcept {
    if (!ok_ || buffer_.size() - size_ < n) ok_ = false;
    return ok_;
  }
  // Inside a bundle an element is preceded by its int32 size, filled in by endElement.
  std::size_t beginElement() noexcept {
    if (depth_ == 0) return size_;
    if (!reserve(4)) return size_;
    size_ += 4;
    return size_;
  }
  void endElement(std::size_t start) noexcept {
    if (!ok_ || depth_ == 0) return;
    detail::putBig32(buffer_.data() + start - 4, static_cast<std::uint32_t>(size_ - start));
  }
  void putString(std::string_view s) noexcept {
    const std::size_t n = detail::padded(s.size() + 1);
    if (!reserve(n)) return;
    std::memcpy(buffer_.data() + size_, s.data(), s.size());
    std::memset(buffer_.data() + size_ + s.size(), 0, n - s.size());
    size_ += n;
  }
  template <class T>
  static char tagOf(const T& value) noexcept {
    if constexpr (std::is_same_v<T, bool>) return value ? 'T' : 'F';
    else return detail::typeTag<T>();
  }
  template <class T>
  void putArgument(const T& value) noexcept {
    if constexpr (std::is_same_v<T, std::int32_t>) {
      if (!reserve(4)) return;
      detail::putBig32(buffer_.data() + size_, static_cast<std::uint32_t>(value));
      size_ += 4;
    } else if constexpr (std::is_same_v<T, float>) {
      if (!reserve(4)) return;
      detail::putBig32(buffer_.data() + size_, std::bit_cast<std::uint32_t>(value));
      size_ += 4;
    } else if constexpr (std::is_same_v<T, double>) {
      if (!reserve(8)) return;
      detail::putBig64(buffer_.data() + size_, std::bit_cast<std::uint64_t>(value));
      size_ += 8;
    } else if constexpr (std::is_same_v<T, std::int64_t>) {
      if (!reserve(8)) return;
      detail::putBig64(buffer_.data() + size_, static_cast<std::uint64_t>(value));
      size_ += 8;
    } else if constexpr (std::is_same_v<T, bool>) {
      // T and F carry no bytes.
    } else {
      putString(std::string_view(value));
    }
  }

  std::span<char> buffer_;
  std::size_t size_ = 0;
  std::array<std::size_t, 8> open_{};
  std::size_t depth_ = 0;
  bool ok_ = true;
};

/// One argument of a received message; `type` is its OSC type tag.
struct Argument {
  char type = 0;
  std::int64_t integer = 0;  ///< 'i', 'h'
  double real = 0.0;         ///< 'f', 'd'
  std::string_view text{};   ///< 's', 'S'
  std::span<const char> blob{};  ///< 'b'

  /// A number of any numeric type as double ('i', 'h', 'f', 'd'); false for others.
  [[nodiscard]] bool number(double& out) const noexcept {
    if (type == 'f' || type == 'd') out = real;
    else if (type == 'i' || type == 'h') out = static_cast<double>(integer);
    else return false;
    return true;
  }
};

/// A received message: its address, type tags (without the comma) and argument bytes.
/// Arguments are read in order with next(); the message refers into the packet.
class Message {
 public:
  Message() = default;
  Message(std::string_view address, std::string_view tags, std::span<const char> data,
          std::uint64_t time_tag) noexcept
      : address_(address), tags_(tags), data_(data), time_tag_(time_tag) {}

  [[nodiscard]] std::string_view address() const noexcept { return address_; }
  [[nodiscard]] std::string_view typeTags() const noexcept { return tags_; }
  [[nodiscard]] std::size_t argumentCount() const noexcept { return tags_.size(); }
  /// The time tag of the innermost enclosing bundle (`immediately` for a bare message).
  [[nodiscard]] std::uint64_t timeTag() const noexcept { return time_tag_; }

  /// Reads the next argument; false at the end or when the data is short (error() says so).
  bool next(Argument& out) noexcept {
    if (tag_at_ >= tags_.size()) return false;
    const char type = tags_[tag_at_];
    out = Argument{};
    out.type = type;
    const std::size_t left = data_.size() - data_at_;
    const char* at = data_.data() + data_at_;
    std::size_t used = 0;
    switch (type) {
      case 'i':
      case 'f':
      case 'r':
      case 'c':
        if (left < 4) return fail("argument data is short");
        if (type == 'f') out.real = std::bit_cast<float>(detail::getBig32(at));
        else out.integer = static_cast<std::int32_t>(detail::getBig32(at));
        used = 4;
        break;
      case 'h':
      case 'd':
      case 't':
        if (left < 8) return fail("argument data is short");
        if (type == 'd') out.real = std::bit_cast<double>(detail::getBig64(at));
        else out.integer = static_cast<std::int64_t>(detail::getBig64(at));
        used = 8;
        break;
      case 's':
      case 'S': {
        const void* nul = std::memchr(at, 0, left);
        if (nul == nullptr) return fail("a string argument is not terminated");
        const auto length = static_cast<std::size_t>(static_cast<const char*>(nul) - at);
        used = detail::padded(length + 1);
        if (used > left) return fail("a string argument is not padded");
        out.text = std::string_view(at, length);
        break;
      }
      case 'b': {
        if (left < 4) return fail("blob size is short");
        const std::uint32_t n = detail::getBig32(at);
        if (n > left - 4 || detail::padded(n) > left - 4) return fail("blob data is short");
        out.blob = std::span<const char>(at + 4, n);
        used = 4 + detail::padded(n);
        break;
      }
      case 'T':
      case 'F':
      case 'N':
      case 'I':
        out.integer = type == 'T' ? 1 : 0;
        break;
      default:
        return fail("unknown type tag");
    }
    data_at_ += used;
    ++tag_at_;
    return true;
  }

  /// Why the last next() failed, or nullptr.
  [[nodiscard]] const char* error() const noexcept { return error_; }

 private:
  bool fail(const char* why) noexcept {
    error_ = why;
    return false;
  }
  std::string_view address_{}, tags_{};
  std::span<const char> data_{};
  std::uint64_t time_tag_ = immediately;
  std::size_t tag_at_ = 0, data_at_ = 0;
  const char* error_ = nullptr;
};

/// The result of parse(): ok, or the reason the packet was rejected.
struct ParseResult {
  const char* error = nullptr;  ///< nullptr when the whole packet parsed
  std::size_t messages = 0;     ///< messages handed to the visitor
  explicit operator bool() const noexcept { return error == nullptr; }
};

namespace detail {
inline bool readString(std::span<const char> data, std::size_t& at, std::string_view& out) noexcept {
  if (at >= data.size()) return false;
  const void* nul = std::memchr(data.data() + at, 0, data.size() - at);
  if (nul == nullptr) return false;
  const auto length = static_cast<std::size_t>(static_cast<const char*>(nul) - (data.data() + at));
  const std::size_t used = padded(length + 1);
  if (used > data.size() - at) return false;
  out = std::string_view(data.data() + at, length);
  at += used;
  return true;
}

template <class Visitor>
const char* parseElement(std::span<const char> data, std::uint64_t time_tag, int depth,
                         Visitor& visit, std::size_t& messages) noexcept {
  if (data.size() < 4 || (data.size() & 3) != 0) return "packet size is not a multiple of 4";
  if (data[0] == '#') {
    if (data.size() < 16 || std::memcmp(data.data(), "#bundle", 8) != 0)
      return "not a bundle header";
    if (depth >= 8) return "bundles nested too deeply";
    const std::uint64_t tag = getBig64(data.data() + 8);
    std::size_t at = 16;
    while (at < data.size()) {
      if (data.size() - at < 4) return "bundle element size is short";
      const std::uint32_t n = getBig32(data.data() + at);
      at += 4;
      if (n > data.size() - at) return "bundle element runs past the packet";
      if (const char* e = parseElement(data.subspan(at, n), tag, depth + 1, visit, messages))
        return e;
      at += n;
    }
    return nullptr;
  }
  if (data[0] != '/') return "an address must start with '/'";
  std::size_t at = 0;
  std::string_view address, tags;
  if (!readString(data, at, address)) return "address is not terminated";
  if (at == data.size()) {
    // OSC 1.0 allows a message without a type tag string (older senders): no arguments.
    visit(Message(address, {}, {}, time_tag));
    ++messages;
    return nullptr;
  }
  if (data[at] != ',') return "type tag string must start with ','";
  if (!readString(data, at, tags)) return "type tag string is not terminated";
  tags.remove_prefix(1);
  visit(Message(address, tags, data.subspan(at), time_tag));
  ++messages;
  return nullptr;
}
}  // namespace detail

/// Parses one UDP packet (a message or a bundle, nested up to 8 deep) and calls
/// `visit(Message&&)` for every message in order. Stops at the first malformed element,
/// returning why; messages before it have been visited. Arguments are parsed lazily by
/// Message::next(), which reports their own errors.
template <class Visitor>
ParseResult parse(std::span<const char> packet, Visitor&& visit) noexcept {
  ParseResult result;
  result.error = detail::parseElement(packet, immediately, 0, visit, result.messages);
  return result;
}

}  // namespace kiip::stream::osc
