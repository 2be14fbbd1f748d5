#pragma once
// The inspector's recently opened files, kept in $XDG_CONFIG_HOME/geomatch/recent.json
// (default ~/.config/geomatch/recent.json), newest first, at most 12.
#include <filesystem>
#include <string>
#include <vector>

namespace geomatch::app {

class RecentFiles {
 public:
  explicit RecentFiles(std::filesystem::path store = DefaultStore());
  const std::vector<std::string>& items() const { return items_; }
  // Moves `entry` to the front and saves (atomically; a failure to save is not an error).
  void Add(const std::string& entry);
  static std::filesystem::path DefaultStore();

 private:
  std::filesystem::path store_;
  std::vector<std::string> items_;
};

}  // namespace geomatch::app
