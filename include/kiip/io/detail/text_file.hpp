// SPDX-License-Identifier: MIT
// Whole-file text I/O for the text readers and writers (TRC, BVH, marker sets): read a
// file into a string (an error context's form and a kiip::fail one), write a string to a
// file (kiip::fail).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

#include "kiip/config.hpp"
#include "kiip/io/detail/parse_error.hpp"

namespace kiip::io::detail {

/// The bytes of the file at `path`, unchanged (no line-ending translation), into `text`.
/// Set-up code: allocates. A file that cannot be opened or read is an error (ReaderFailed)
/// naming the path.
inline bool readTextFile(ParseError& error, std::string& text, const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return error.io("cannot open '", path, "' for reading");
  text.clear();
  // One read of the whole file when its size is known (no regrowing copies of a large
  // file); then blocks until the end, for pipes or a file that grew meanwhile.
  if (std::fseek(file, 0, SEEK_END) == 0) {
    const long size = std::ftell(file);
    std::rewind(file);
    if (size > 0) {
      text.resize(static_cast<std::size_t>(size));
      text.resize(std::fread(text.data(), 1, text.size(), file));
    }
  }
  char buffer[1 << 16];
  for (;;) {
    const std::size_t got = std::fread(buffer, 1, sizeof buffer, file);
    text.append(buffer, got);
    if (got < sizeof buffer) break;
  }
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) return error.io("cannot read '", path, "'");
  return true;
}

/// The same, returning the bytes; errors through kiip::fail.
inline std::string readTextFile(const std::string& path) {
  return valueOrFail(std::string(), [&](ParseError& error, std::string& text) {
    return readTextFile(error, text, path);
  });
}

/// Replaces the file at `path` with `text`, byte for byte. A failure to open, write or
/// close is a kiip::fail naming the path.
inline void writeTextFile(const std::string& path, std::string_view text) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) fail("cannot open '" + path + "' for writing");
  const bool wrote = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const bool closed = std::fclose(file) == 0;
  if (!wrote || !closed) fail("cannot write '" + path + "'");
}

/// The last component of a path ("data/walk.trc" -> "walk.trc"), for file headers that
/// record their own name.
inline std::string_view fileNameOf(std::string_view path) noexcept {
  const std::size_t slash = path.find_last_of("/\\");
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}

}  // namespace kiip::io::detail
