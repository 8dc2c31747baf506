// SPDX-License-Identifier: MIT
// The log policies a pipeline chooses from (docs/logging.md): FileLog (default, kiip.log),
// StreamLog (any std::ostream) and NullLog (compiles away), plus the KIIP_POST_* /
// KIIP_WRITE_* macros with the compile-time floor. Umbrella header for kiip/log/.
#pragma once

#include <cstddef>
#include <iostream>
#include <string>
#include <utility>

#include "kiip/log/basic_log.hpp"
#include "kiip/log/concept.hpp"
#include "kiip/log/level.hpp"
#include "kiip/log/macros.hpp"
#include "kiip/log/null_log.hpp"
#include "kiip/log/sinks.hpp"

namespace kiip {

/// The default log: appends to "kiip.log" in the working directory, opened at the first
/// line written. setPath() chooses another file before then.
///
/// **Example**
/// \code
///   kiip::FileLog log;                       // nothing is opened yet
///   log.setPath("/tmp/session.log");
///   log.write(kiip::LogLevel::Info, "calibration started");
///   log.post(kiip::LogLevel::Warning, "frame %d rejected", 42);   // frame thread
///   log.flush();                                                  // any other thread
/// \endcode
class FileLog : public BasicLog<FileSink> {
 public:
  explicit FileLog(std::size_t ring_capacity = default_capacity) : BasicLog(ring_capacity) {}
  explicit FileLog(std::string path, std::size_t ring_capacity = default_capacity)
      : BasicLog(ring_capacity, std::move(path)) {}

  /// False (and no change) once the file has been opened by a first line.
  bool setPath(std::string path) {
    return withSink([&](FileSink& sink) { return sink.setPath(std::move(path)); });
  }
  [[nodiscard]] std::string path() const {
    return withSink([](const FileSink& sink) { return sink.path(); });
  }
};

/// Writes to a std::ostream that outlives the log (std::cerr by default).
class StreamLog : public BasicLog<StreamSink> {
 public:
  StreamLog() : StreamLog(std::cerr) {}
  explicit StreamLog(std::ostream& stream, std::size_t ring_capacity = default_capacity)
      : BasicLog(ring_capacity, stream) {}
};

static_assert(LogPolicy<FileLog>);
static_assert(LogPolicy<StreamLog>);
static_assert(LogPolicy<NullLog>);

}  // namespace kiip
