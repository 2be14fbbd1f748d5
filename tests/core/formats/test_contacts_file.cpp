#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/formats/contacts_file.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

const char* kSix = "[[0,0,0],[0.01,0,0],[0,0.01,0],[0,0,0.01],[0.01,0.01,0],[0,0.01,0.01]]";

std::string ErrorOf(const std::filesystem::path& path) {
  try {
    ReadContacts(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Contacts, HugeCoordinatesAreRejected) {
  TempDir dir;
  const auto path =
      dir.Write("huge.json", R"({"contacts": [[0,0,0],[1e300,0,0],[0,0.01,0],[0,0,0.01],[0.01,0.01,0],[0,0.01,0.01]]})");
  const std::string error = ErrorOf(path);
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;
  EXPECT_NE(error.find("10000 m"), std::string::npos) << error;
}

TEST(Contacts, RoundTripKeepsPointsNormalsFlagsAndWeights) {
  TempDir dir;
  ContactSet c;
  c.hand = "barrett";
  c.object = "contactdb+apple";
  c.points.setRandom();
  c.normals.setRandom();
  c.has_normals = true;
  c.flags = {true, false, true, true, false, true};
  c.weights = {1, 0.3, 1, 1, 0.3, 1};
  WriteContacts(dir / "c.json", c);
  const ContactSet back = ReadContacts(dir / "c.json");
  EXPECT_EQ(back.hand, "barrett");
  EXPECT_EQ(back.object, "contactdb+apple");
  EXPECT_TRUE(back.points.isApprox(c.points, 1e-15));
  EXPECT_TRUE(back.has_normals);
  EXPECT_TRUE(back.normals.isApprox(c.normals, 1e-15));
  EXPECT_EQ(back.flags, c.flags);
  EXPECT_EQ(back.weights, c.weights);
}

TEST(Contacts, FlagsLowerTheWeightOfNoContactKeypoints) {
  TempDir dir;
  const auto path = dir.Write("c.json", std::string("{\"contacts\": ") + kSix +
                                            ", \"flags\": [true,true,false,true,true,true]}");
  const ContactSet c = ReadContacts(path);
  EXPECT_FALSE(c.has_normals);
  EXPECT_EQ(c.weights[2], kNoContactWeight);
  EXPECT_EQ(c.weights[0], 1.0);
}

TEST(Contacts, BadFilesNameTheFileAndTheProblem) {
  TempDir dir;
  const auto five = dir.Write("five.json", "{\"contacts\": [[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}");
  EXPECT_NE(ErrorOf(five).find("must list 6 points, got 5"), std::string::npos) << ErrorOf(five);
  EXPECT_NE(ErrorOf(five).find("five.json"), std::string::npos);
  const auto short_row = dir.Write("row.json", "{\"contacts\": [[0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}");
  EXPECT_NE(ErrorOf(short_row).find("contacts[0] must be [x, y, z]"), std::string::npos) << ErrorOf(short_row);
  const auto huge = dir.Write("nan.json", "{\"contacts\": [[1e999,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}");
  EXPECT_FALSE(ErrorOf(huge).empty());
  const auto weights = dir.Write("w.json", std::string("{\"contacts\": ") + kSix + ", \"weights\": [1,1,1,1,1,-2]}");
  EXPECT_NE(ErrorOf(weights).find("weights[5] must be finite and non-negative"), std::string::npos) << ErrorOf(weights);
  const auto none = dir.Write("none.json", "[1, 2]");
  EXPECT_NE(ErrorOf(none).find("expected an object with \"contacts\""), std::string::npos);
  EXPECT_NE(ErrorOf(dir / "missing.json").find("missing.json"), std::string::npos);
}

}  // namespace
}  // namespace geomatch
