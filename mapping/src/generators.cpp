#include "vmcs/mapping/generators.hpp"
#include "vmcs/mapping/input_file.hpp"
#include "vmcs/mapping/output_file.hpp"

#include "vmcs/mapping/occupancy_world.hpp"

#include <octomap/OcTree.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <vector>

namespace vmcs::mapping {

const char* toString(WorldKind k) {
  switch (k) {
    case WorldKind::Forest:
      return "forest";
    case WorldKind::Urban:
      return "urban";
    case WorldKind::Boxes:
      return "boxes";
  }
  return "?";
}

WorldKind parseWorldKind(const std::string& s) {
  if (s == "forest") return WorldKind::Forest;
  if (s == "urban") return WorldKind::Urban;
  if (s == "boxes") return WorldKind::Boxes;
  throw std::invalid_argument("expected forest, urban or boxes, got '" + s + "'");
}

namespace {

struct Grid {
  int nx, ny, nz;
  double res;
  std::vector<std::uint8_t> occ;
  [[nodiscard]] std::size_t at(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(ny) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(nx) +
           static_cast<std::size_t>(i);
  }
  [[nodiscard]] Vec3 centre(int i, int j, int k) const { return (Vec3(i, j, k) + Vec3::Constant(0.5)) * res; }
};

/// Marks every cell whose centre is inside the solid described by @p inside (given the
/// solid's bounding box) as occupied.
template <class Inside>
void paint(Grid& g, const Vec3& lo, const Vec3& hi, Inside inside) {
  const int i0 = std::max(0, static_cast<int>(std::floor(lo.x() / g.res))),
            i1 = std::min(g.nx - 1, static_cast<int>(std::ceil(hi.x() / g.res)));
  const int j0 = std::max(0, static_cast<int>(std::floor(lo.y() / g.res))),
            j1 = std::min(g.ny - 1, static_cast<int>(std::ceil(hi.y() / g.res)));
  const int k0 = std::max(0, static_cast<int>(std::floor(lo.z() / g.res))),
            k1 = std::min(g.nz - 1, static_cast<int>(std::ceil(hi.z() / g.res)));
  for (int k = k0; k <= k1; ++k)
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (inside(g.centre(i, j, k))) g.occ[g.at(i, j, k)] = 1;
}

}  // namespace

std::unique_ptr<octomap::OcTree> generateWorld(const GeneratorOptions& o) {
  if (!(o.density > 0.0 && o.density <= 0.5))
    throw std::invalid_argument("density: expected a value in (0, 0.5], got " + formatNumber(o.density));
  if (!(o.resolution >= 0.05 && o.resolution <= 5.0))
    throw std::invalid_argument("resolution: expected a value in [0.05, 5] m, got " + formatNumber(o.resolution));
  if (!o.size.allFinite() || (o.size.array() < 4.0 * o.resolution).any() || (o.size.array() > 2000.0).any())
    throw std::invalid_argument("size: expected every side in [4 resolution, 2000] m");
  const Vec3 cells = o.origin / o.resolution;
  if (!o.origin.allFinite() || (cells.array() - cells.array().round()).abs().maxCoeff() > 1e-6 ||
      o.origin.cwiseAbs().maxCoeff() > 1e5)
    throw std::invalid_argument(
        "origin: expected a corner on the voxel lattice (each component a multiple of the "
        "resolution " +
        formatNumber(o.resolution) + " m, at most 1e5 m), got " + formatPoint(o.origin));
  Grid g{static_cast<int>(std::lround(o.size.x() / o.resolution)),
         static_cast<int>(std::lround(o.size.y() / o.resolution)),
         static_cast<int>(std::lround(o.size.z() / o.resolution)),
         o.resolution,
         {}};
  const std::size_t total =
      static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny) * static_cast<std::size_t>(g.nz);
  if (total > 100'000'000)
    throw std::invalid_argument("size/resolution: expected at most 1e8 voxels, got " + std::to_string(total));
  g.occ.assign(total, 0);

  std::seed_seq seq{static_cast<std::uint32_t>(o.seed), static_cast<std::uint32_t>(o.seed >> 32),
                    static_cast<std::uint32_t>(o.kind), 0x6d6170u};
  std::mt19937_64 rng(seq);
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const Vec3 centre = 0.5 * o.size;
  const double W = o.size.x(), L = o.size.y(), H = o.size.z();
  const double ground = W * L;

  switch (o.kind) {
    case WorldKind::Forest: {
      const double meanArea = M_PI * 0.65 * 0.65;
      const int n = static_cast<int>(std::lround(o.density * ground / meanArea));
      for (int t = 0; t < n; ++t) {
        const double r = U(0.3, 1.0);
        const double x = U(0, W), y = U(0, L);
        const double top = H * U(0.5, 1.0);
        paint(g, Vec3(x - r, y - r, 0), Vec3(x + r, y + r, top), [&](const Vec3& p) {
          return (p.x() - x) * (p.x() - x) + (p.y() - y) * (p.y() - y) <= r * r && p.z() <= top;
        });
      }
      break;
    }
    case WorldKind::Urban: {
      const double meanArea = 12.5 * 12.5;
      const int n = std::max(1, static_cast<int>(std::lround(o.density * ground / meanArea)));
      for (int b = 0; b < n; ++b) {
        const double sx = U(5, 20), sy = U(5, 20), h = U(5.0, H);
        const double x = U(0, W - sx), y = U(0, L - sy);
        paint(g, Vec3(x, y, 0), Vec3(x + sx, y + sy, h), [&](const Vec3& p) {
          return p.x() >= x && p.x() <= x + sx && p.y() >= y && p.y() <= y + sy && p.z() <= h;
        });
      }
      break;
    }
    case WorldKind::Boxes: {
      const double meanVol = 6.0 * 6.0 * 6.0;
      const int n = std::max(1, static_cast<int>(std::lround(o.density * W * L * H / meanVol)));
      for (int b = 0; b < n; ++b) {
        // One draw per statement: argument order is unspecified (GCC right to left, clang
        // left to right). z, y, x is GCC's order, kept so the shipped maps stay the same.
        const double sz = U(2, 10);
        const double sy = U(2, 10);
        const double sx = U(2, 10);
        const Vec3 s(sx, sy, sz);
        const double lz = U(0, std::max(0.0, H - s.z()));
        const double ly = U(0, L - s.y());
        const double lx = U(0, W - s.x());
        const Vec3 lo(lx, ly, lz);
        const Vec3 hi = lo + s;
        paint(g, lo, hi,
              [&](const Vec3& p) { return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all(); });
      }
      break;
    }
  }
  // Keep the mission's start area free.
  const double cr2 = o.clearRadius * o.clearRadius;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if ((g.centre(i, j, k) - centre).squaredNorm() <= cr2) g.occ[g.at(i, j, k)] = 0;

  auto tree = std::make_unique<octomap::OcTree>(o.resolution);
  // Cell centres at (i + 0.5) res line up with OctoMap's voxel centres when the box
  // starts at a multiple of the resolution (the origin is checked to be one). The world is
  // built in [0, size] and moved to [origin, origin + size].
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 c = o.origin + g.centre(i, j, k);
        const bool occ = g.occ[g.at(i, j, k)] != 0;
        tree->updateNode(
            octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())),
            occ ? tree->getClampingThresMaxLog() : tree->getClampingThresMinLog(), true);
      }
    }
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

namespace {
/// Writes a map file all or nothing: @p write fills the staged file's stream.
template <class Write>
void writeStagedMap(const std::string& path, Write write) {
  StagedFile staged(path);
  {
    std::ofstream f(staged.path(), std::ios::binary | std::ios::trunc);
    if (!f) throw MapError(path + ": cannot write map file");
    bool ok = false;
    errno = 0;
    {
      const QuietOctomap quiet;
      ok = write(f);
    }
    if (!ok || !f.flush())
      throwWriteFailure<MapError>(path + ": writing the map failed", writeFailureCause(errno, staged.path()));
  }
  if (const std::error_code ec = staged.commit())
    throw MapError(path + ": cannot move the map into place (" + ec.message() + ")");
}
}  // namespace

void writeBinaryTree(const octomap::OcTree& tree, const std::string& path) {
  writeStagedMap(path, [&](std::ostream& f) { return tree.writeBinaryConst(f); });
}

void writeMapFile(octomap::OcTree& tree, const std::string& path) {
  const bool full = path.size() >= 3 && path.compare(path.size() - 3, 3, ".ot") == 0;
  if (!full && !(path.size() >= 3 && path.compare(path.size() - 3, 3, ".bt") == 0))
    throw MapError("--output: expected a file name ending in .bt or .ot, got " + quoteValue(path, 200));
  if (!full) {
    // What OcTree::writeBinary does before it writes (graph2tree's .bt).
    tree.toMaxLikelihood();
    tree.prune();
    writeBinaryTree(tree, path);
    return;
  }
  writeStagedMap(path, [&](std::ostream& f) { return tree.write(f); });
}

}  // namespace vmcs::mapping
