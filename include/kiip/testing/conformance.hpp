// SPDX-License-Identifier: MIT
// What the policy conformance suites (rotation_conformance.hpp, convention_conformance.hpp)
// return: the checks run and the ones that failed, in words. Test code, not the pipeline:
// it allocates and depends on no test framework, so any framework can assert on it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace kiip::testing {

/// Counts allocations for the "never allocates" checks: return the number of heap
/// allocations made so far (for instance from a replaced global operator new). nullptr:
/// those checks are skipped and say so in ConformanceReport::skipped.
using AllocationCount = long long (*)() noexcept;

/// The outcome of one conformance run.
struct ConformanceReport {
  std::string policy;                 ///< the name given to the run
  std::size_t checks = 0;             ///< individual comparisons made
  std::vector<std::string> failures;  ///< "check: what went wrong", the first few per check
  std::vector<std::string> skipped;   ///< checks that could not run, and why

  [[nodiscard]] bool ok() const noexcept { return failures.empty(); }

  /// One line per failure (and per skipped check) under a "policy: N checks, M failed" line.
  [[nodiscard]] std::string summary() const {
    std::string out = policy + ": " + std::to_string(checks) + " checks, " +
                      std::to_string(failures.size()) + " failed";
    for (const std::string& f : failures) out += "\n  FAILED " + f;
    for (const std::string& s : skipped) out += "\n  skipped " + s;
    return out;
  }

  /// Records one comparison; on failure keeps the message (at most `kPerCheck` per check
  /// name, so one broken property does not bury the others).
  void expect(bool passed, std::string_view check, std::string_view detail = {}) {
    ++checks;
    if (passed) return;
    std::size_t same = 0;
    for (const std::string& f : failures)
      if (f.compare(0, check.size(), check) == 0 && f.size() > check.size() &&
          f[check.size()] == ':')
        ++same;
    if (same >= kPerCheck) return;
    std::string message(check);
    message += ": ";
    message += detail.empty() ? std::string_view("failed") : detail;
    failures.push_back(std::move(message));
  }

  static constexpr std::size_t kPerCheck = 3;
};

}  // namespace kiip::testing
