// The law reads the table in place and sums its products in Eigen's order
// (firmware/src/law/table_cursor.inl): this checks that claim bit for bit against
// Eigen's own fixed-size products, compiled as the core is (EIGEN_DONT_VECTORIZE,
// -ffp-contract=off), for every joint count and both shapes the law uses (N x N model
// blocks, the N x 2N gain), and that a step read in place on a stored step is the
// stored values themselves, -0 included; with the increments stored (format 4, arms of
// up to 3 joints) too.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <random>

#include "law/table_cursor.inl"
#include "repetita/firmware/testing/synthetic_table.hpp"

#ifndef EIGEN_DONT_VECTORIZE
#error "compile as the core is: EIGEN_DONT_VECTORIZE (and -ffp-contract=off)"
#endif

using repetita::fw::detail::LerpOf;
using repetita::fw::detail::mat_vec;
using Lerp = LerpOf<false>;       // a + f (b - a)
using LerpInc = LerpOf<true>;     // a + f d, d = fl(b - a) stored

namespace {

std::uint32_t bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Values spread over magnitudes, so that the summation order shows in the low bits.
template <class Rng>
float value(Rng& rng) {
  std::uniform_real_distribution<float> mant(-1.f, 1.f);
  std::uniform_int_distribution<int> exp(-12, 12);
  return std::ldexp(mant(rng), exp(rng));
}

template <int R, int C>
void check_shape(std::uint32_t seed) {
  using Mat = Eigen::Matrix<float, R, C, Eigen::RowMajor>;
  using Vec = Eigen::Matrix<float, C, 1>;
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 200; ++trial) {
    float a[R * C], b[R * C], d[R * C], interp[R * C], x[C];
    const float f = static_cast<float>(1 + trial % 19) / 20.f;
    for (int i = 0; i < R * C; ++i) {
      a[i] = value(rng);
      b[i] = value(rng);
      d[i] = b[i] - a[i];  // the stored increment
      interp[i] = a[i] + f * (b[i] - a[i]);  // what TableCursor::step_at stores
    }
    for (float& v : x) v = value(rng);
    const Eigen::Matrix<float, R, 1> want = Eigen::Map<const Mat>(interp) * Eigen::Map<const Vec>(x);
    float plain[R], in_place[R], with_increments[R];
    mat_vec<R, C>(interp, x, plain);
    mat_vec<R, C>(Lerp{a, b, f}, x, in_place);
    mat_vec<R, C>(LerpInc{a, d, f}, x, with_increments);
    for (int i = 0; i < R; ++i) {
      INFO(R << " x " << C << ", trial " << trial << ", row " << i);
      REQUIRE(bits(plain[i]) == bits(want(i)));
      REQUIRE(bits(in_place[i]) == bits(want(i)));
      REQUIRE(bits(with_increments[i]) == bits(want(i)));
    }
  }
}

template <int N>
void check_joints() {
  check_shape<N, N>(100u + N);
  check_shape<N, 2 * N>(200u + N);
}

}  // namespace

TEST_CASE("fw products: the in-place products are Eigen's fixed-size products, bit for bit", "[firmware]") {
  check_joints<1>();
  check_joints<2>();
  check_joints<3>();
  check_joints<4>();
  check_joints<5>();
  check_joints<6>();
  check_joints<7>();
}

TEST_CASE("fw products: a stored step read in place is its stored values, -0 included", "[firmware]") {
  const float a[] = {-0.f, 0.f, 1.f, -3.5e-30f, 7.25e30f, -1.f, 1e-45f /* denormal */};
  const Lerp stored{a, a, -0.f};  // TableCursor::ref() on a stored step
  for (int i = 0; i < 7; ++i) CHECK(bits(stored[i]) == bits(a[i]));
  // with f = +0 instead, -0 would come back as +0: the reason for -0
  const Lerp plus_zero{a, a, 0.f};
  CHECK(bits(plus_zero[0]) != bits(a[0]));
  // with the increments: the zero increment (TableCursor's on a stored step), and f = -0
  const float zero[7] = {};
  const LerpInc stored_inc{a, zero, -0.f};
  for (int i = 0; i < 7; ++i) CHECK(bits(stored_inc[i]) == bits(a[i]));
}

// Every value a Ref gives, at every phase, is step_at()'s (the interpolated copy), bit for
// bit: with the increments for 3 joints, from b - a for 4.
template <int N>
void check_refs_are_step_at(repetita::fw::Interpolation interp, std::uint32_t stride) {
  using repetita::fw::TableCursor;
  using repetita::fw::TableStep;
  auto t = repetita::fw::testing::make_random_table<N>(8u * stride, stride, 7u);
  t.header.interpolation = static_cast<std::uint32_t>(interp);
  const auto view = t.view();
  REQUIRE((view.increments != nullptr) == TableCursor<N>::kIncrements);
  TableCursor<N> c;
  c.attach(t.header, t.steps.data(), view.increments);
  for (std::uint32_t k = 0; k < t.header.n_steps; ++k) {
    INFO("N " << N << ", interpolation " << static_cast<int>(interp) << ", stride " << stride << ", k " << k);
    TableStep<N> want;
    c.step_at(k, want);
    const typename TableCursor<N>::Ref r = c.ref(k);
    const float* wa = &want.q_d_rad[0];
    const repetita::fw::detail::Lerp<N> got{&r.a->q_d_rad[0], &r.b->q_d_rad[0], r.f};
    for (int i = 0; i < repetita::fw::table_step_floats(N); ++i) REQUIRE(bits(got[i]) == bits(wa[i]));
  }
}

TEST_CASE("fw products: a step read in place is step_at's, with and without the stored increments", "[firmware]") {
  using repetita::fw::Interpolation;
  STATIC_REQUIRE(repetita::fw::TableCursor<3>::kIncrements);
  STATIC_REQUIRE(!repetita::fw::TableCursor<4>::kIncrements);
  for (const Interpolation interp : {Interpolation::kLinear, Interpolation::kHold}) {
    for (const std::uint32_t stride : {1u, 3u, 20u}) {
      check_refs_are_step_at<3>(interp, stride);
      check_refs_are_step_at<4>(interp, stride);
    }
  }
}

TEST_CASE("fw products: refs(k) is ref(k) and ref(k - 1) from one division", "[firmware]") {
  using repetita::fw::Interpolation;
  using repetita::fw::TableCursor;
  for (const Interpolation interp : {Interpolation::kLinear, Interpolation::kHold}) {
    for (const std::uint32_t stride : {1u, 2u, 4u, 20u}) {
      const auto t = repetita::fw::testing::make_zero_table<3>(8u * stride, stride, 1e-3f, 40.f, interp);
      TableCursor<3> c;
      c.attach(t.header, t.steps.data(), t.view().increments);
      for (std::uint32_t k = 0; k < t.header.n_steps; ++k) {
        INFO("interpolation " << static_cast<int>(interp) << ", stride " << stride << ", k " << k);
        TableCursor<3>::Ref now{}, before{};
        c.refs(k, now, before);
        const TableCursor<3>::Ref want_now = c.ref(k), want_before = c.ref(c.previous(k));
        CHECK(now.a == want_now.a);
        CHECK(now.b == want_now.b);
        CHECK(bits(now.f) == bits(want_now.f));
        CHECK(before.a == want_before.a);
        CHECK(before.b == want_before.b);
        CHECK(bits(before.f) == bits(want_before.f));
      }
    }
  }
}
