#include "vmcs/mapping/distance_transform.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>

namespace vmcs::mapping {

namespace {
/// Squared 1D distance transform (Felzenszwalb & Huttenlocher 2012) of f into d. The
/// parabola intersections are computed in double: q*q in float is inexact past 4096 cells,
/// enough to pick the wrong parabola on long axes (a review's analysis; not reproduced in
/// a 1D test), and the collision broad phase trusts the field to within its stated error.
void edt1d(const std::vector<float>& f, std::vector<float>& d, std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  constexpr float inf = std::numeric_limits<float>::infinity();
  constexpr double dinf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -dinf;
  z[1] = dinf;
  for (int q = 1; q < n; ++q) {
    if (f[static_cast<std::size_t>(q)] == inf) continue;
    while (true) {
      const int p = v[static_cast<std::size_t>(k)];
      if (f[static_cast<std::size_t>(p)] == inf) {
        v[static_cast<std::size_t>(k)] = q;
        z[static_cast<std::size_t>(k)] = -dinf;
        z[static_cast<std::size_t>(k) + 1] = dinf;
        break;
      }
      const double fq = static_cast<double>(f[static_cast<std::size_t>(q)]);
      const double fp = static_cast<double>(f[static_cast<std::size_t>(p)]);
      const double s = ((fq + static_cast<double>(q) * q) - (fp + static_cast<double>(p) * p)) / (2.0 * (q - p));
      if (s <= z[static_cast<std::size_t>(k)] && k > 0) {
        --k;
        continue;
      }
      if (s <= z[static_cast<std::size_t>(k)]) {  // k == 0: q dominates from -inf
        v[0] = q;
        z[1] = dinf;
        break;
      }
      ++k;
      v[static_cast<std::size_t>(k)] = q;
      z[static_cast<std::size_t>(k)] = s;
      z[static_cast<std::size_t>(k) + 1] = dinf;
      break;
    }
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(k) + 1] < static_cast<double>(q)) ++k;
    const int p = v[static_cast<std::size_t>(k)];
    const double dq = static_cast<double>(q - p);
    d[static_cast<std::size_t>(q)] =
        f[static_cast<std::size_t>(p)] == inf
            ? inf
            : static_cast<float>(dq * dq + static_cast<double>(f[static_cast<std::size_t>(p)]));
  }
}
}  // namespace

void squaredDistanceTransform(std::vector<float>& g, int nx, int ny, int nz) {
  const int dims[3] = {nx, ny, nz};
  const std::size_t stride[3] = {1, static_cast<std::size_t>(nx),
                                 static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)};
  const int maxDim = std::max({nx, ny, nz});
  std::vector<float> f(static_cast<std::size_t>(maxDim)), d(static_cast<std::size_t>(maxDim));
  std::vector<double> z(static_cast<std::size_t>(maxDim) + 1);
  std::vector<int> v(static_cast<std::size_t>(maxDim));
  for (int axis = 0; axis < 3; ++axis) {
    const int n = dims[axis];
    f.resize(static_cast<std::size_t>(n));
    d.resize(static_cast<std::size_t>(n));
    v.resize(static_cast<std::size_t>(n));
    z.resize(static_cast<std::size_t>(n) + 1);
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int u = 0; u < dims[a1]; ++u) {
      for (int w = 0; w < dims[a2]; ++w) {
        const std::size_t base = static_cast<std::size_t>(u) * stride[a1] + static_cast<std::size_t>(w) * stride[a2];
        for (int q = 0; q < n; ++q)
          f[static_cast<std::size_t>(q)] = g[base + static_cast<std::size_t>(q) * stride[axis]];
        edt1d(f, d, v, z);
        for (int q = 0; q < n; ++q)
          g[base + static_cast<std::size_t>(q) * stride[axis]] = d[static_cast<std::size_t>(q)];
      }
    }
  }
}

}  // namespace vmcs::mapping
