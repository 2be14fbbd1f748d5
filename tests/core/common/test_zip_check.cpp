// Zip archives against their own CRC-32s (checkpoints, PyTorch pickles): the project's PyTorch-
// saved fixtures pass, and every kind of damage is one error naming the file and the entry.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "core/common/error.h"
#include "core/common/zip_check.h"

namespace geomatch {
namespace {

const std::filesystem::path kFixture = std::filesystem::path(GEOMATCH_SOURCE_DIR) / "tests/fixtures/multidex/one_entry.pt";

std::string Bytes() {
  std::ifstream in(kFixture, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string ErrorOf(const std::string& bytes) {
  try {
    VerifyZipBytes(bytes, "x.pt");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ZipCheck, PyTorchSavedArchivesPass) {
  for (const char* name : {"one_entry.pt", "multidex_small.pt", "object_point_clouds.pt", "wrong_q_size.pt"}) {
    const auto entries = VerifyZipArchive(kFixture.parent_path() / name);
    EXPECT_GE(entries.size(), 3u) << name;
  }
  const auto entries = VerifyZipArchive(kFixture);
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[1].name, "one_entry/data/0");
  EXPECT_EQ(entries[1].size, 24576u);
  EXPECT_TRUE(LooksLikeZip(Bytes()));
  EXPECT_FALSE(LooksLikeZip("\x80\x02}q"));
}

TEST(ZipCheck, EveryDamageIsOneErrorNamingTheEntry) {
  const std::string good = Bytes();
  const size_t data = good.find("one_entry/data/0") + 16;  // the tensor's bytes follow its local header
  std::string flipped = good;
  flipped[data + 200] ^= 0x01;
  EXPECT_EQ(ErrorOf(flipped), "x.pt: entry 'one_entry/data/0' fails its CRC-32 check: the file is corrupt");
  EXPECT_NE(ErrorOf(good.substr(0, good.size() / 2)).find("x.pt: not a zip archive, or truncated"), std::string::npos);
  EXPECT_NE(ErrorOf(good.substr(0, 10)).find("x.pt: not a zip archive (too short)"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(100, 'z')).find("no end-of-directory record"), std::string::npos);
  // The directory pointing past the end of the file, or at something that is not an entry.
  const size_t end = good.rfind(std::string("PK\x05\x06", 4));
  std::string moved = good;
  moved[end + 19] = '\x7f';
  EXPECT_NE(ErrorOf(moved).find("central directory lies past the end"), std::string::npos) << ErrorOf(moved);
  std::string shifted = good;
  shifted[end + 16] ^= 0x04;
  EXPECT_NE(ErrorOf(shifted).find("damaged central directory"), std::string::npos) << ErrorOf(shifted);
  EXPECT_THROW(VerifyZipArchive(kFixture.parent_path() / "missing.pt"), Error);
  EXPECT_EQ(ErrorOf(good), "");
}

}  // namespace
}  // namespace geomatch
