// Loops of a length known at compile time for the small dimensions the arm and the task spaces
// use: with_fixed_dim(d, f) calls f(std::integral_constant<int, d>{}) for 2 <= d <= 12 and f(d)
// otherwise, so that one loop body, written once against `const int n = dim;`, is compiled both
// fully unrolled and general. The same operations in the same order either way: the results are
// bit-identical.
#pragma once

#include <type_traits>
#include <utility>

namespace ilogmr {

//! The dimensions given a compile-time length.
using FixedDims = std::integer_sequence<int, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12>;

namespace detail {
template <class F, int... Ds>
bool with_fixed_dim(int d, F&& f, std::integer_sequence<int, Ds...>) {
  bool r = false;
  const bool fixed = ((d == Ds && (r = f(std::integral_constant<int, Ds>{}), true)) || ...);
  return fixed ? r : f(d);
}
}  // namespace detail

//! f(std::integral_constant<int, d>{}) when 2 <= d <= 12, else f(d); f returns bool.
template <class F>
bool with_fixed_dim(int d, F&& f) {
  return detail::with_fixed_dim(d, std::forward<F>(f), FixedDims{});
}

}  // namespace ilogmr
