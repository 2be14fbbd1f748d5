#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>

#include "core/common/error.h"
#include "core/geometry/primitives.h"
#include "core/geometry/surface_field.h"
#include "core/geometry/surface_sampler.h"

namespace geomatch {
namespace {

double LongestEdge(const TriMesh& mesh) {
  double longest = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int e = 0; e < 3; ++e) {
      longest = std::max(longest, (mesh.vertices.row(mesh.faces(f, e)) - mesh.vertices.row(mesh.faces(f, (e + 1) % 3))).norm());
    }
  }
  return longest;
}

// Every edge of a closed mesh without T-junctions is shared by exactly two faces, in opposite directions.
bool Watertight(const TriMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int e = 0; e < 3; ++e) ++directed[{mesh.faces(f, e), mesh.faces(f, (e + 1) % 3)}];
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1 || directed.count({edge.second, edge.first}) == 0) return false;
  }
  return true;
}

TEST(SurfaceField, SubdivisionShortensEdgesAndKeepsTheSurfaceClosedAndItsVolume) {
  const TriMesh box = MakeBox(Eigen::Vector3d(0.1, 0.04, 0.02));
  ASSERT_TRUE(Watertight(box));
  const TriMesh fine = Subdivided(box, 0.01);
  EXPECT_LE(LongestEdge(fine), 0.01);
  EXPECT_GT(fine.NumFaces(), 20 * box.NumFaces());
  EXPECT_TRUE(Watertight(fine));
  EXPECT_NEAR(SignedVolume(fine), SignedVolume(box), 1e-12);
  EXPECT_NEAR(SurfaceArea(fine), SurfaceArea(box), 1e-12);
}

TEST(SurfaceField, SubdivisionStopsAtTheVertexCap) {
  const TriMesh box = MakeBox(Eigen::Vector3d(0.1, 0.1, 0.1));
  const TriMesh capped = Subdivided(box, 1e-4, 2000);
  EXPECT_LE(capped.NumVertices(), 2000);
  EXPECT_GT(capped.NumVertices(), box.NumVertices());
  EXPECT_TRUE(Watertight(capped));
}

TEST(SurfaceField, InterpolationReproducesSamplesAndASmoothField) {
  const TriMesh sphere = MakeSphere(0.05, 24, 48);
  const PointCloud cloud = SampleSurface(sphere, 2048, 3).cloud;
  std::vector<float> height(static_cast<size_t>(cloud.Size()));
  for (int i = 0; i < cloud.Size(); ++i) height[i] = static_cast<float>(cloud.points(i, 2));
  // At the samples themselves: their own values.
  const std::vector<float> at_samples = InterpolateField(cloud.points, height, cloud.points);
  for (int i = 0; i < cloud.Size(); ++i) ASSERT_FLOAT_EQ(at_samples[i], height[i]);
  // At the mesh's vertices: close to the field z (a few mm between samples).
  const std::vector<float> at_vertices = InterpolateField(cloud.points, height, sphere.vertices);
  double worst = 0;
  for (int v = 0; v < sphere.NumVertices(); ++v) worst = std::max(worst, std::abs(at_vertices[v] - sphere.vertices(v, 2)));
  EXPECT_LT(worst, 0.006);
}

TEST(SurfaceField, BadFieldsAreRefused) {
  const Points points = Points::Random(10, 3);
  const Points at = points;
  EXPECT_THROW(InterpolateField(points, std::vector<float>(9, 0.f), at), Error);
  std::vector<float> values(10, 0.f);
  values[3] = std::nanf("");
  EXPECT_THROW(InterpolateField(points, values, at), Error);
  EXPECT_THROW(InterpolateField(Points(0, 3), {}, at), Error);
  EXPECT_THROW(Subdivided(MakeBox(Eigen::Vector3d::Ones()), 0), Error);
}

}  // namespace
}  // namespace geomatch
