#pragma once
// Triangle mesh as plain Eigen matrices. Units: metres. The frame is whatever the caller says
// (a mesh file's own frame, a link frame, or world).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace geomatch {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct TriMesh {
  Vertices vertices;  // V x 3, metres
  Faces faces;        // F x 3, indices into vertices, counter-clockwise = outward

  int NumVertices() const { return static_cast<int>(vertices.rows()); }
  int NumFaces() const { return static_cast<int>(faces.rows()); }
  bool Empty() const { return faces.rows() == 0; }
};

// Returns p' = T * p for every vertex.
TriMesh Transformed(const TriMesh& mesh, const Eigen::Isometry3d& T);
// Scales each axis (URDF mesh scale), then flips face winding if the scale mirrors.
TriMesh Scaled(const TriMesh& mesh, const Eigen::Vector3d& scale);
// Appends `other` to `mesh` (indices shifted).
void Append(TriMesh& mesh, const TriMesh& other);

Eigen::AlignedBox3d Bounds(const TriMesh& mesh);
double SurfaceArea(const TriMesh& mesh);
// Signed volume by the divergence theorem; positive for a closed outward-oriented mesh.
double SignedVolume(const TriMesh& mesh);
// The centre of the enclosed volume (of uniform density), the mesh's frame; the bounds' centre for
// a mesh that encloses nothing.
Eigen::Vector3d VolumeCentroid(const TriMesh& mesh);
// Unit normal of face f (zero vector for a degenerate face).
Eigen::Vector3d FaceNormal(const TriMesh& mesh, int f);

}  // namespace geomatch
