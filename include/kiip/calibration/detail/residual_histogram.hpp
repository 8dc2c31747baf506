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
  /// 1 + floor(log10(r / kLowest) * kBinsPerDecade), clamped to the bins: the count of lower
  /// bin edges at or below r, by a branch-free binary search (a logarithm per residual was a
  /// tenth of the calibration's time).
  static int binOf(double r) noexcept {
    if (!(r > kLowest)) return 0;
    const std::array<double, kBins>& edge = lowerEdges();
    int b = 1;  // edge[b] <= r holds; find the last such b
    for (int step = 128; step > 0; step /= 2)
      b = b + step < kBins && edge[static_cast<std::size_t>(b + step)] <= r ? b + step : b;
    return b;
  }
  /// edge[b] = kLowest * 10^((b - 1) / kBinsPerDecade): bin b >= 1 holds [edge[b], edge[b+1]).
  static const std::array<double, kBins>& lowerEdges() noexcept {
    static const std::array<double, kBins> edges = [] {
      std::array<double, kBins> e{};
      for (int b = 1; b < kBins; ++b) e[static_cast<std::size_t>(b)] = upperEdge(b - 1);
      return e;
    }();
    return edges;
  }
  static double upperEdge(int b) noexcept {
    return kLowest * std::pow(10.0, static_cast<double>(b) / kBinsPerDecade);
  }

  std::array<long, kBins> bins_{};
  long count_ = 0;
};

}  // namespace kiip::detail
