// The likelihood-maps file (predict --maps): it round-trips, the writer refuses what the reader
// would refuse, and a truncated or inconsistent file is a one-line error naming it.
#include <gtest/gtest.h>

#include <fstream>

#include "core/common/error.h"
#include "core/formats/likelihood_maps_file.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

LikelihoodMaps SmallMaps(int n) {
  LikelihoodMaps m;
  m.hand = "gripper3";
  m.object = "sphere";
  m.points = Points::Random(n, 3);
  for (int k = 0; k < 6; ++k) {
    std::vector<float> l(n);
    for (int v = 0; v < n; ++v) l[v] = 0.01f * static_cast<float>((v * 7 + k) % 100);
    m.likelihood.push_back(l);
  }
  MapsGrasp g;
  g.rank = 3;
  g.vertex = {0, 1, 2, 3, 4, n - 1};
  g.marginals.assign(5, std::vector<float>(n, 0.25f));
  g.q = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5};
  m.grasps.push_back(g);
  return m;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(LikelihoodMapsFile, RoundTripsExactly) {
  TempDir dir;
  const LikelihoodMaps m = SmallMaps(40);
  WriteLikelihoodMaps(dir / "m.json", m);
  const LikelihoodMaps back = ReadLikelihoodMaps(dir / "m.json");
  EXPECT_EQ(back.hand, m.hand);
  EXPECT_EQ(back.object, m.object);
  EXPECT_EQ(back.points, m.points);
  EXPECT_EQ(back.likelihood, m.likelihood);
  ASSERT_EQ(back.grasps.size(), 1u);
  EXPECT_EQ(back.grasps[0].rank, 3);
  EXPECT_EQ(back.grasps[0].vertex, m.grasps[0].vertex);
  EXPECT_EQ(back.grasps[0].marginals, m.grasps[0].marginals);
  EXPECT_EQ(back.grasps[0].q, m.grasps[0].q);
}

TEST(LikelihoodMapsFile, InconsistentMapsAreRefusedOnWriteAndRead) {
  TempDir dir;
  LikelihoodMaps m = SmallMaps(10);
  m.likelihood.pop_back();
  EXPECT_NE(ErrorOf([&] { WriteLikelihoodMaps(dir / "m.json", m); }).find("needs 6 likelihood maps"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "m.json"));
  m = SmallMaps(10);
  m.grasps[0].vertex[2] = 10;
  EXPECT_NE(ErrorOf([&] { WriteLikelihoodMaps(dir / "m.json", m); }).find("outside the cloud"), std::string::npos);
  m = SmallMaps(10);
  m.grasps[0].marginals.pop_back();
  EXPECT_NE(ErrorOf([&] { WriteLikelihoodMaps(dir / "m.json", m); }).find("5 AR marginals"), std::string::npos);

  // A file cut short, and one whose map is shorter than its cloud.
  WriteLikelihoodMaps(dir / "good.json", SmallMaps(10));
  std::ifstream in(dir / "good.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cut = dir.Write("cut.json", text.substr(0, text.size() / 2));
  const std::string cut_error = ErrorOf([&] { ReadLikelihoodMaps(cut); });
  EXPECT_NE(cut_error.find(cut.string()), std::string::npos) << cut_error;
  const auto short_map =
      dir.Write("short.json", R"({"hand":"h","object":"o","points":[[0,0,0],[1,0,0]],"likelihood":[[0],[0],[0],[0],[0],[0]],"grasps":[]})");
  const std::string short_error = ErrorOf([&] { ReadLikelihoodMaps(short_map); });
  EXPECT_NE(short_error.find("one value per point"), std::string::npos) << short_error;
  EXPECT_NE(short_error.find(short_map.string()), std::string::npos) << short_error;
}

}  // namespace
}  // namespace geomatch
