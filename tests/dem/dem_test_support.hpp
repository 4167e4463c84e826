// Small builders and checks shared by the DEM tests (tests/dem, tests/dem_experiments).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "dem/polygon.hpp"

namespace soilprobe::dem::test {

/// An axis-aligned w x h rectangle centred at the origin, as a PolygonShape.
inline PolygonShape rectangle(double w, double h) {
  const std::vector<Eigen::Vector2d> v = {
      {-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}};
  return make_polygon_shape(v, nullptr, "test rectangle");
}

/// A regular n-gon of circumradius r, first vertex at angle `phase`.
inline PolygonShape regular_polygon(int n, double r, double phase = 0.0) {
  std::vector<Eigen::Vector2d> v;
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2.0 * 3.14159265358979323846 * k / n;
    v.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return make_polygon_shape(v, nullptr, "test polygon");
}

/// Whether two serialized states (serialize_state) are the same bytes; if not, the message
/// says where they part. (A state is megabytes of binary: EXPECT_EQ would print both whole.)
inline ::testing::AssertionResult same_bytes(const std::string& a, const std::string& b) {
  if (a == b) return ::testing::AssertionSuccess();
  const auto common = static_cast<std::ptrdiff_t>(std::min(a.size(), b.size()));
  const auto first = std::mismatch(a.begin(), a.begin() + common, b.begin());
  return ::testing::AssertionFailure() << "the serialized states differ: " << a.size() << " and "
                                       << b.size() << " bytes, the first difference at byte "
                                       << (first.first - a.begin());
}

}  // namespace soilprobe::dem::test
