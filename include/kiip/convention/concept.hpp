// SPDX-License-Identifier: MIT
// What a coordinate convention is (docs/conventions.md): the host's axes, matrix layout and units,
// as a concept that the pipeline checks once, with a static_assert naming the missing member.
// Conversion itself lives in convert.hpp and happens only at the API boundary.
#pragma once

#include <concepts>
#include <type_traits>

#include "kiip/core/types.hpp"

namespace kiip {

/// Extension point for host types you cannot (or would rather not) edit: specialise
/// `kiip::ConventionTraits<YourTag>` with the three members below instead of putting them in
/// the tag itself. The primary template is empty, which means "the members live in C".
///
/// Specializations (or the convention type itself) should provide:
///   - `template <class S> static kiip::Mat3<S> basis() noexcept;`
///     maps Kiip's axes (right-handed, y-up) onto the host's: v_host = basis * v_kiip.
///     It must be orthonormal (usually a signed permutation); det −1 for a left-handed host.
///   - `static constexpr bool row_vectors;` true if the host multiplies row vectors,
///     p' = p * M: its matrices are the transposes of Kiip's, translation in the bottom row.
///   - `static constexpr double units_per_metre;` 1 for a metre host, 100 for centimetres.
template <class C>
struct ConventionTraits {};

namespace detail {

template <class T>
concept HasConventionBasis = requires {
  { T::template basis<float>() } noexcept -> std::same_as<Mat3<float>>;
  { T::template basis<double>() } noexcept -> std::same_as<Mat3<double>>;
};

template <class T>
concept HasConventionRowVectors = requires {
  { T::row_vectors } -> std::convertible_to<bool>;
  typename std::bool_constant<static_cast<bool>(T::row_vectors)>;  // a compile-time constant
};

template <class T>
concept HasConventionUnits = requires {
  { T::units_per_metre } -> std::convertible_to<double>;
  typename std::integral_constant<bool, (static_cast<double>(T::units_per_metre) > 0.0)>;
};

template <class T>
concept ConventionMembers =
    HasConventionBasis<T> && HasConventionRowVectors<T> && HasConventionUnits<T>;

/// Where C's members live: a ConventionTraits specialisation if there is one, else C itself.
template <class C>
struct ConventionSourceImpl {
  using type = C;
};
template <class C>
  requires ConventionMembers<ConventionTraits<C>>
struct ConventionSourceImpl<C> {
  using type = ConventionTraits<C>;
};

}  // namespace detail

/// The type that actually holds C's members (C, or kiip::ConventionTraits<C>).
template <class C>
using convention_source_t = typename detail::ConventionSourceImpl<C>::type;

/// A host coordinate convention: see ConventionTraits for the members it needs.
template <class C>
concept CoordinateConvention = detail::ConventionMembers<convention_source_t<C>>;

namespace detail {

/// One static_assert per member, so the error names exactly what is missing. Returns true
/// so it can sit inside another static_assert or a constexpr initialiser.
template <class C>
constexpr bool checkConvention() {
  using T = convention_source_t<C>;
  static_assert(HasConventionBasis<T>,
                "kiip: a coordinate convention needs `template <class S> static kiip::Mat3<S> "
                "basis() noexcept` (maps Kiip's y-up axes onto the host's: v_host = basis * "
                "v_kiip), either in the type or in a kiip::ConventionTraits<> specialisation");
  static_assert(HasConventionRowVectors<T>,
                "kiip: a coordinate convention needs `static constexpr bool row_vectors` "
                "(true if the host computes p' = p * M)");
  static_assert(HasConventionUnits<T>,
                "kiip: a coordinate convention needs `static constexpr double "
                "units_per_metre` (> 0; 1 for metres, 100 for centimetres)");
  if constexpr (HasConventionUnits<T>) {
    static_assert(static_cast<double>(T::units_per_metre) > 0.0,
                  "kiip: a coordinate convention needs units_per_metre > 0");
  }
  return CoordinateConvention<C>;
}

// The members as Convert<C> reads them, with harmless stand-ins when one is missing, so
// that a wrong convention produces the messages above and little else.
template <class C>
constexpr bool conventionRowVectors() noexcept {
  using T = convention_source_t<C>;
  if constexpr (HasConventionRowVectors<T>) {
    return static_cast<bool>(T::row_vectors);
  } else {
    return false;
  }
}
template <class C>
constexpr double conventionUnitsPerMetre() noexcept {
  using T = convention_source_t<C>;
  if constexpr (HasConventionUnits<T>) {
    return static_cast<double>(T::units_per_metre);
  } else {
    return 1.0;
  }
}
template <class C, class S>
Mat3<S> conventionBasis() noexcept {
  using T = convention_source_t<C>;
  if constexpr (HasConventionBasis<T>) {
    return T::template basis<S>();
  } else {
    return Mat3<S>::Identity();
  }
}

}  // namespace detail

}  // namespace kiip
