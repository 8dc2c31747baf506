// SPDX-License-Identifier: MIT
// The reader policy (docs/readers.md): where frames come from. A reader is polled without
// blocking and answers with a new frame, no data yet, end of stream, or an error.
#pragma once

#include <concepts>
#include <cstdint>
#include <string_view>

#include "kiip/core/marker.hpp"

namespace kiip {

enum class ReadResult : std::uint8_t {
  Frame,   ///< `frame` holds a new frame
  NoData,  ///< nothing new yet; poll again later
  End,     ///< the stream is over (a file played to its end)
  Error,   ///< the reader failed; error() says why
};

/// A reader of frames of type Frame (a MarkerFrame<S, markerCount>):
///   ReadResult poll(Frame& frame) noexcept;   // never blocks, never allocates
///   std::string_view error() const noexcept;  // why the last poll returned Error
/// Markers are in marker-set order, in Kiip's frame (y-up, metres); a reader of files or of a
/// vendor stream converts on the way in. frame.time is seconds since the stream started.
template <class R, class Frame>
concept MarkerReader = requires(R& reader, const R& const_reader, Frame& frame) {
  { reader.poll(frame) } noexcept -> std::same_as<ReadResult>;
  { const_reader.error() } noexcept -> std::convertible_to<std::string_view>;
};

namespace detail {
template <class R, class Frame>
constexpr bool checkReader() {
  static_assert(MarkerReader<R, Frame>,
                "kiip: a reader needs `kiip::ReadResult poll(Frame&) noexcept` (Frame = "
                "kiip::MarkerFrame<Scalar, markerCount>) and `std::string_view error() const "
                "noexcept`");
  return true;
}
}  // namespace detail

/// A reader that never has data: for hosts that push frames themselves.
template <class Frame>
struct NullReader {
  ReadResult poll(Frame&) noexcept { return ReadResult::NoData; }
  [[nodiscard]] std::string_view error() const noexcept { return {}; }
};

}  // namespace kiip
