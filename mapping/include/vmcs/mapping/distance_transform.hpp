#pragma once
/// @file
/// The squared Euclidean distance transform of a 3D grid (Felzenszwalb and Huttenlocher
/// 2012, separable: one 1D pass per axis), shared by the world's clearance field and the
/// fit's survey of free space.

#include <vector>

namespace vmcs::mapping {

/// In place: @p g holds 0 at the sites and +inf elsewhere, cell (i, j, k) at index
/// (k @p ny + j) @p nx + i; on return each cell holds its squared centre-to-centre distance,
/// in cells, to the nearest site (+inf when there is none). O(cells).
void squaredDistanceTransform(std::vector<float>& g, int nx, int ny, int nz);

}  // namespace vmcs::mapping
