// Forward-mode second-order automatic differentiation: a value with its
// gradient and Hessian with respect to N independent variables, carried
// through +, −, × and √ by the chain rule. Used where a small scalar
// function of a few node coordinates must be differentiated twice exactly
// (a face's area element and normal as functions of its node coordinates,
// gap_derivatives.cc); N is a compile-time size so that the loops unroll
// (12 there: four nodes × three coordinates).
#pragma once

#include <array>
#include <cmath>

namespace cmg::transfer {

template <int N>
struct Dual2 {
  double v = 0.0;
  std::array<double, N> g{};      ///< ∂v/∂x_i
  std::array<double, N * N> h{};  ///< ∂²v/∂x_i∂x_j, row-major (symmetric)

  Dual2& operator+=(const Dual2& b) {
    v += b.v;
    for (int i = 0; i < N; ++i) g[i] += b.g[i];
    for (int i = 0; i < N * N; ++i) h[i] += b.h[i];
    return *this;
  }
  Dual2& operator-=(const Dual2& b) {
    v -= b.v;
    for (int i = 0; i < N; ++i) g[i] -= b.g[i];
    for (int i = 0; i < N * N; ++i) h[i] -= b.h[i];
    return *this;
  }
  Dual2& operator*=(double c) {
    v *= c;
    for (int i = 0; i < N; ++i) g[i] *= c;
    for (int i = 0; i < N * N; ++i) h[i] *= c;
    return *this;
  }
};

template <int N>
Dual2<N> operator+(Dual2<N> a, const Dual2<N>& b) {
  return a += b;
}
template <int N>
Dual2<N> operator-(Dual2<N> a, const Dual2<N>& b) {
  return a -= b;
}
template <int N>
Dual2<N> operator*(double c, Dual2<N> a) {
  return a *= c;
}

template <int N>
Dual2<N> operator*(const Dual2<N>& a, const Dual2<N>& b) {
  Dual2<N> r;
  r.v = a.v * b.v;
  for (int i = 0; i < N; ++i) r.g[i] = a.v * b.g[i] + b.v * a.g[i];
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      r.h[i * N + j] = a.v * b.h[i * N + j] + b.v * a.h[i * N + j] + a.g[i] * b.g[j] + b.g[i] * a.g[j];
  return r;
}

/// f(a) for a scalar function with f(a.v) = f0, f'(a.v) = f1, f''(a.v) = f2.
template <int N>
Dual2<N> apply(const Dual2<N>& a, double f0, double f1, double f2) {
  Dual2<N> r;
  r.v = f0;
  for (int i = 0; i < N; ++i) r.g[i] = f1 * a.g[i];
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) r.h[i * N + j] = f1 * a.h[i * N + j] + f2 * a.g[i] * a.g[j];
  return r;
}

template <int N>
Dual2<N> sqrt(const Dual2<N>& a) {
  const double s = std::sqrt(a.v);
  return apply(a, s, 0.5 / s, -0.25 / (s * a.v));
}

/// Three components (a point, a tangent, a normal).
template <int N>
using Dual2Vec = std::array<Dual2<N>, 3>;

template <int N>
Dual2<N> dot(const Dual2Vec<N>& a, const Dual2Vec<N>& b, int dim) {
  Dual2<N> r = a[0] * b[0];
  for (int c = 1; c < dim; ++c) r += a[c] * b[c];
  return r;
}

template <int N>
Dual2Vec<N> cross(const Dual2Vec<N>& a, const Dual2Vec<N>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace cmg::transfer
