#pragma once
// Closed, outward-oriented triangle meshes of simple shapes, centred at the origin. Used for URDF
// primitive geometry and for the project's generated objects. Units: metres.
#include "core/geometry/tri_mesh.h"

namespace geomatch {

TriMesh MakeBox(const Eigen::Vector3d& size);
// Axis along z, from -length/2 to +length/2 (URDF convention).
TriMesh MakeCylinder(double radius, double length, int segments = 32);
TriMesh MakeSphere(double radius, int rings = 16, int segments = 32);
// Torus in the xy-plane: `major` is the ring radius, `minor` the tube radius.
TriMesh MakeTorus(double major, double minor, int ring_segments = 48, int tube_segments = 16);

}  // namespace geomatch
