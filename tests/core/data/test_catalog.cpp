#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/data/catalog.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

TEST(Catalog, BuiltinHandsAndObjectsNeedNoData) {
  const auto hands = KnownHands(std::nullopt);
  EXPECT_NE(std::find(hands.begin(), hands.end(), "gripper2"), hands.end());
  EXPECT_NE(std::find(hands.begin(), hands.end(), "gripper3"), hands.end());
  const auto objects = KnownObjects(std::nullopt);
  for (const char* o : {"box", "cylinder", "sphere", "torus"}) {
    EXPECT_NE(std::find(objects.begin(), objects.end(), o), objects.end()) << o;
    EXPECT_TRUE(std::filesystem::exists(ResolveObject(o, std::nullopt)));
  }
}

TEST(Catalog, UnknownNamesListTheKnownOnes) {
  try {
    ResolveHand("robonaut", std::nullopt);
    ADD_FAILURE();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("unknown hand 'robonaut'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("gripper2"), std::string::npos) << msg;
  }
  EXPECT_THROW(ResolveObject("teapot", std::nullopt), Error);
  EXPECT_THROW(ResolveObject("/no/such/mesh.stl", std::nullopt), Error);
}

TEST(Catalog, DataSetHandsAndObjectsResolve) {
  GEOMATCH_REQUIRE_DATA(data);
  const auto hands = KnownHands(data);
  for (const auto& info : testing::kDataHands) {
    EXPECT_NE(std::find(hands.begin(), hands.end(), info.name), hands.end()) << info.name;
  }
  // Hands named in the meta file but absent from the data set are not offered.
  EXPECT_EQ(std::find(hands.begin(), hands.end(), "tonghand"), hands.end());
  EXPECT_TRUE(std::filesystem::exists(ResolveObject("contactdb+mug", data)));
  EXPECT_TRUE(std::filesystem::exists(ResolveObject("ycb+mustard_bottle", data)));
  EXPECT_THROW(ResolveObject("contactdb+apple", data), Error);  // held-out validation object
}

}  // namespace
}  // namespace geomatch
