#pragma once
// Shared test helpers: temporary folders and access to the optional outside data set.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/data/catalog.h"

namespace geomatch::testing {

// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // Writes `text` to path()/name and returns the full path.
  std::filesystem::path Write(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

// GEOMATCH_DATA, or nullopt when unset (tests that need it then skip).
DataRoot TestDataRoot();

// The five hands of the GenDexGrasp data set with their DOF counts.
struct DataHandInfo {
  const char* name;
  int dof;
};
inline constexpr DataHandInfo kDataHands[] = {
    {"ezgripper", 4}, {"barrett", 8}, {"robotiq_3finger", 11}, {"allegro", 16}, {"shadowhand", 24}};

}  // namespace geomatch::testing

#define GEOMATCH_REQUIRE_DATA(root)                                            \
  const ::geomatch::DataRoot root = ::geomatch::testing::TestDataRoot();       \
  if (!root) GTEST_SKIP() << "GEOMATCH_DATA is not set; skipping data-set test"
