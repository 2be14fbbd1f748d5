#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/geometry/point_cloud_io.h"
#include "core/geometry/primitives.h"
#include "core/geometry/surface_sampler.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

TEST(PointCloudIo, PlyAndXyzRoundTrip) {
  TempDir dir;
  const PointCloud cloud = SampleSurface(MakeSphere(0.05), 300, 2).cloud;
  for (const char* name : {"c.ply", "c.xyz"}) {
    WritePointCloud(dir / name, cloud);
    const PointCloud back = ReadPointCloud(dir / name);
    ASSERT_EQ(back.Size(), 300) << name;
    ASSERT_TRUE(back.HasNormals()) << name;
    EXPECT_LT((back.points - cloud.points).cwiseAbs().maxCoeff(), 1e-7) << name;
    EXPECT_LT((back.normals - cloud.normals).cwiseAbs().maxCoeff(), 1e-6) << name;
  }
}

TEST(PointCloudIo, AsciiPlyWithExtraPropertiesReads) {
  TempDir dir;
  const auto path = dir.Write("a.ply",
                              "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\n"
                              "property double y\nproperty double z\nproperty uchar red\n"
                              "end_header\n1 2 3 255\n4 5 6 0\n");
  const PointCloud c = ReadPointCloud(path);
  ASSERT_EQ(c.Size(), 2);
  EXPECT_FALSE(c.HasNormals());
  EXPECT_EQ(c.points(1, 2), 6);
}

void ExpectReadError(const std::filesystem::path& path, const std::string& why) {
  try {
    ReadPointCloud(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

TEST(PointCloudIo, BadFilesGiveNamedErrors) {
  TempDir dir;
  WritePointCloud(dir / "ok.ply", SampleSurface(MakeSphere(0.05), 100, 2).cloud);
  std::ifstream in(dir / "ok.ply", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  ExpectReadError(dir.Write("cut.ply", bytes.substr(0, bytes.size() - 10)), "truncated");
  ExpectReadError(dir.Write("nan.xyz", "0 0 0\nnan 1 2\n"), "non-finite");
  ExpectReadError(dir.Write("huge.xyz", "0 0 0\n1e300 1 2\n"), "10000 m");
  // A header that counts fewer points than the file has (they used to be dropped silently).
  ExpectReadError(dir.Write("short.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                         "property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n"),
                  "after the 1 vertices");
  ExpectReadError(dir.Write("word.xyz", "0 0 zero\n"), "line 1");
  ExpectReadError(dir.Write("mixed.xyz", "0 0 0\n0 0 0 1 0 0\n"), "line 2");
  ExpectReadError(dir.Write("empty.xyz", "# nothing\n"), "empty");
  ExpectReadError(dir.Write("x.pcd", "0 0 0\n"), "unknown point cloud format");
  ExpectReadError(dir / "missing.ply", "not found");
}

}  // namespace
}  // namespace geomatch
