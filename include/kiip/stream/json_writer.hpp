// SPDX-License-Identifier: MIT
// A JSON writer into a fixed buffer: what the Foxglove WebSocket messages of `kiip live` are
// written with on the publishing thread. Numbers in their shortest round-trip form
// (std::to_chars), commas placed by nesting; no allocation, no exceptions.
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace kiip::stream {

/// Writes one JSON value into `buffer`. Once something did not fit (or the nesting went
/// past 32 levels), ok() is false and nothing more is written. A NaN or infinite number is
/// written as null (JSON has no such numbers).
class JsonWriter {
 public:
  explicit JsonWriter(std::span<char> buffer) noexcept : buffer_(buffer) {}

  void beginObject() noexcept { open('{'); }
  void endObject() noexcept { close('}'); }
  void beginArray() noexcept { open('['); }
  void endArray() noexcept { close(']'); }

  /// The next member's name, inside an object.
  void key(std::string_view name) noexcept {
    separate();
    string(name);
    put(':');
    after_key_ = true;
  }

  void value(std::string_view text) noexcept {
    separate();
    string(text);
  }
  void value(const char* text) noexcept { value(std::string_view(text)); }
  void value(bool b) noexcept {
    separate();
    raw(b ? "true" : "false");
  }
  void value(double number) noexcept {
    separate();
    if (!std::isfinite(number)) {
      raw("null");
      return;
    }
    if (number == 0.0) number = 0.0;  // no "-0"
    char digits[32];
    const auto [end, ec] = std::to_chars(digits, digits + sizeof digits, number);
    if (ec != std::errc()) {
      ok_ = false;
      return;
    }
    raw(std::string_view(digits, static_cast<std::size_t>(end - digits)));
  }
  void value(float number) noexcept { value(static_cast<double>(number)); }
  /// Any integer (bool excepted, above).
  template <class I>
    requires(std::is_integral_v<I> && !std::is_same_v<I, bool> && !std::is_same_v<I, char>)
  void value(I number) noexcept {
    separate();
    char digits[24];
    const auto [end, ec] = std::to_chars(digits, digits + sizeof digits, number);
    if (ec != std::errc()) ok_ = false;
    else raw(std::string_view(digits, static_cast<std::size_t>(end - digits)));
  }
  void null() noexcept {
    separate();
    raw("null");
  }

  /// key(name) then value(v).
  template <class T>
  void member(std::string_view name, const T& v) noexcept {
    key(name);
    value(v);
  }

  /// Text already in JSON form (a schema, a pre-encoded fragment), as the next value.
  void rawValue(std::string_view json) noexcept {
    separate();
    raw(json);
  }

  [[nodiscard]] bool ok() const noexcept { return ok_ && depth_ == 0; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::string_view text() const noexcept { return {buffer_.data(), size_}; }
  void clear() noexcept {
    size_ = 0;
    depth_ = 0;
    ok_ = true;
    after_key_ = false;
    first_ = true;
  }

 private:
  void put(char c) noexcept {
    if (!ok_ || size_ >= buffer_.size()) {
      ok_ = false;
      return;
    }
    buffer_[size_++] = c;
  }
  void raw(std::string_view s) noexcept {
    if (!ok_ || buffer_.size() - size_ < s.size()) {
      ok_ = false;
      return;
    }
    std::memcpy(buffer_.data() + size_, s.data(), s.size());
    size_ += s.size();
  }
  void string(std::string_view s) noexcept {
    put('"');
    for (char c : s) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        put('\\');
        put(c);
      } else if (u < 0x20) {
        static constexpr char hex[] = "0123456789abcdef";
        raw("\\u00");
        put(hex[u >> 4]);
        put(hex[u & 0xF]);
      } else {
        put(c);
      }
    }
    put('"');
  }
  // A comma before every value or key but the first in its container; none after a key.
  void separate() noexcept {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!first_) put(',');
    first_ = false;
  }
  void open(char c) noexcept {
    separate();
    if (depth_ >= 32) {
      ok_ = false;
      return;
    }
    put(c);
    ++depth_;
    first_ = true;
  }
  void close(char c) noexcept {
    if (depth_ == 0) {
      ok_ = false;
      return;
    }
    put(c);
    --depth_;
    first_ = false;
  }

  std::span<char> buffer_;
  std::size_t size_ = 0;
  std::size_t depth_ = 0;
  bool ok_ = true;
  bool after_key_ = false;
  bool first_ = true;
};

}  // namespace kiip::stream
