#include "app/inspector/recent_files.h"

#include <algorithm>
#include <cstdlib>

#include "core/common/error.h"
#include "core/common/json_io.h"

namespace geomatch::app {

std::filesystem::path RecentFiles::DefaultStore() {
  std::filesystem::path base;
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg) {
    base = xdg;
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    base = std::filesystem::path(home) / ".config";
  } else {
    base = std::filesystem::temp_directory_path();
  }
  return base / "geomatch" / "recent.json";
}

RecentFiles::RecentFiles(std::filesystem::path store) : store_(std::move(store)) {
  try {
    if (std::filesystem::exists(store_)) {
      const nlohmann::json j = ReadJsonFile(store_);
      if (j.is_array()) {
        for (const auto& e : j) {
          if (e.is_string()) items_.push_back(e.get<std::string>());
        }
      }
    }
  } catch (const Error&) {
    items_.clear();  // a damaged list is only a convenience lost
  }
}

void RecentFiles::Add(const std::string& entry) {
  items_.erase(std::remove(items_.begin(), items_.end(), entry), items_.end());
  items_.insert(items_.begin(), entry);
  if (items_.size() > 12) items_.resize(12);
  try {
    std::filesystem::create_directories(store_.parent_path());
    WriteJsonFileAtomically(store_, items_);
  } catch (const std::exception&) {
  }
}

}  // namespace geomatch::app
