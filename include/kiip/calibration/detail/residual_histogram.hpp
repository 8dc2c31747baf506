// SPDX-License-Identifier: MIT
// An approximate median of rigid-fit residuals in constant memory (log-spaced bins), so the
// calibration can reject flipped limbs and jumped markers without storing every residual.
#pragma once

#include <array>
#include <cmath>

namespace kiip::detail {

class ResidualHistogram {
 public:
  static constexpr int kBinsPerDecade = 20;
  static constexpr double kLowest = 1e-9;  // metres
  static constexpr int kDecades = 9;       // up to 1 m
  static constexpr int kBins = kBinsPerDecade * kDecades + 2;

  void add(double residual) noexcept {
    ++bins_[static_cast<std::size_t>(binOf(residual))];
    ++count_;
  }
  [[nodiscard]] long count() const noexcept { return count_; }
  /// The median to within one bin (12 %); 0 when empty.
  [[nodiscard]] double median() const noexcept {
    if (count_ == 0) return 0.0;
    long seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[static_cast<std::size_t>(b)];
      if (2 * seen >= count_) return upperEdge(b);
    }
    return upperEdge(kBins - 1);
  }

 private:
  static int binOf(double r) noexcept {
    if (!(r > kLowest)) return 0;
    const int b = 1 + static_cast<int>(std::floor(std::log10(r / kLowest) * kBinsPerDecade));
    return b < kBins - 1 ? b : kBins - 1;
  }
  static double upperEdge(int b) noexcept {
    return kLowest * std::pow(10.0, static_cast<double>(b) / kBinsPerDecade);
  }

  std::array<long, kBins> bins_{};
  long count_ = 0;
};

}  // namespace kiip::detail
