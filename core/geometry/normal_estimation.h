#pragma once
// Normals for a bare point cloud (no mesh): the smallest principal axis of each point's k nearest
// neighbours, oriented away from the cloud's centroid. The orientation is right for shapes that
// are star-shaped about their centroid (boxes, balls, bottles) and can flip in deep concavities;
// use mesh normals where the mesh is known.
#include "core/geometry/point_cloud.h"

namespace geomatch {

Points EstimateNormals(const Points& points, int k = 16);

}  // namespace geomatch
