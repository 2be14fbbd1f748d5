#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "core/common/error.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/primitives.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

// The error names the file and says `why`.
void ExpectLoadError(const std::filesystem::path& path, const std::string& why) {
  try {
    LoadMesh(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
  }
}

TEST(MeshIo, ObjAndStlRoundTrip) {
  TempDir dir;
  const TriMesh torus = MakeTorus(0.04, 0.01);
  WriteObj(dir / "t.obj", torus);
  WriteBinaryStl(dir / "t.stl", torus);
  for (const char* name : {"t.obj", "t.stl"}) {
    const TriMesh back = LoadMesh(dir / name);
    EXPECT_EQ(back.NumFaces(), torus.NumFaces()) << name;
    EXPECT_NEAR(SignedVolume(back), SignedVolume(torus), 1e-8) << name;
  }
  // Unmerged STL keeps the raw corner order: vertex k is corner k % 3 of triangle k / 3.
  const TriMesh raw = LoadMesh(dir / "t.stl", {.merge_vertices = false});
  ASSERT_EQ(raw.NumVertices(), 3 * torus.NumFaces());
  EXPECT_TRUE(raw.vertices.row(4).isApprox(torus.vertices.row(torus.faces(1, 1)), 1e-6));
}

TEST(MeshIo, AsciiPlyLoads) {
  TempDir dir;
  const auto path = dir.Write("tri.ply",
                              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                              "property float y\nproperty float z\nelement face 1\n"
                              "property list uchar int vertex_indices\nend_header\n"
                              "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const TriMesh mesh = LoadMesh(path);
  EXPECT_EQ(mesh.NumFaces(), 1);
  EXPECT_NEAR(SurfaceArea(mesh), 0.5, 1e-12);
}

TEST(MeshIo, MissingFileIsNamed) { ExpectLoadError("/nonexistent/dir/part.stl", "not found"); }

TEST(MeshIo, EmptyFileIsNamed) {
  TempDir dir;
  ExpectLoadError(dir.Write("empty.stl", ""), "empty");
}

TEST(MeshIo, BinaryStlWithNoTrianglesIsRejected) {
  TempDir dir;
  std::string bytes(84, '\0');  // header + zero triangle count
  ExpectLoadError(dir.Write("zero.stl", bytes), dir.path().string());
}

TEST(MeshIo, GarbageIsUnreadable) {
  TempDir dir;
  ExpectLoadError(dir.Write("junk.obj", "this is not \x01\x02 a mesh\n"), "junk.obj");
}

// Issue 27: what passes isfinite but no computation survives, and a mesh with nothing to touch.
TEST(MeshIo, HugeCoordinatesAndAreaFreeMeshesAreRejected) {
  TempDir dir;
  ExpectLoadError(dir.Write("huge.obj", "v 0 0 0\nv 1e6 0 0\nv 0 1 0\nf 1 2 3\n"), "10000 m");
  ExpectLoadError(dir.Write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), "no triangle with area");
}

TEST(MeshIo, NanVerticesAreRejected) {
  TempDir dir;
  ExpectLoadError(dir.Write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "non-finite");
}

TEST(MeshIo, TruncatedBinaryStlIsRejected) {
  TempDir dir;
  WriteBinaryStl(dir / "full.stl", MakeBox({1, 1, 1}));
  std::ifstream in(dir / "full.stl", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  ExpectLoadError(dir.Write("cut.stl", bytes.substr(0, 84 + 50 * 5 + 20)), "cut.stl");
}

TEST(MeshIo, WriterCreatesItsFolderAndLeavesNothingOnFailure) {
  TempDir dir;
  WriteObj(dir / "new" / "folder" / "out.obj", MakeBox({1, 1, 1}));
  EXPECT_TRUE(std::filesystem::exists(dir / "new" / "folder" / "out.obj"));
  const auto plain = dir.Write("plain", "a regular file, not a folder");
  EXPECT_THROW(WriteObj(plain / "out.obj", MakeBox({1, 1, 1})), Error);
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace geomatch
