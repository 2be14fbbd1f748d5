#include "core/common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/common/error.h"
#include "core/common/input_file.h"

namespace geomatch {
namespace {

std::filesystem::path TempPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return tmp;
}

void SyncFile(const std::filesystem::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write) {
  CheckReplaceable(path);
  const std::filesystem::path parent =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::error_code made;
  std::filesystem::create_directories(parent, made);
  if (made || !std::filesystem::is_directory(parent)) {
    ThrowFileError(path, "cannot create the folder " + parent.string() + (made ? " (" + made.message() + ")" : ""));
  }
  const std::filesystem::path tmp = TempPathFor(path);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) ThrowFileError(path, std::string("cannot open for writing: ") + std::strerror(errno));
      write(out);
      out.flush();
      if (!out) ThrowFileError(path, "write failed (disk full?)");
    }
    SyncFile(tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) ThrowFileError(path, "cannot rename temporary file into place: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

void WriteTextAtomically(const std::filesystem::path& path, std::string_view text) {
  WriteFileAtomically(path, [&](std::ostream& out) { out.write(text.data(), text.size()); });
}

void PrepareOutput(const std::filesystem::path& path, bool is_folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!is_folder) CheckReplaceable(path);
  // The nearest folder that exists: nothing is created now, so a command that fails later (bad
  // input found after this check) leaves no empty folders behind; the writers create the rest.
  fs::path folder = fs::absolute(is_folder ? path : (path.has_parent_path() ? path.parent_path() : fs::path(".")), ec);
  while (!fs::exists(folder, ec) && folder.has_parent_path() && folder != folder.parent_path()) folder = folder.parent_path();
  if (!fs::is_directory(folder, ec)) ThrowFileError(path, folder.string() + " is a file, not a folder");
  const fs::path probe = folder / (".geomatch-write-probe-" + std::to_string(::getpid()));
  {
    std::ofstream out(probe);
    if (!out) ThrowFileError(path, "cannot write in " + folder.string() + " (" + std::strerror(errno) + ")");
  }
  fs::remove(probe, ec);
}

}  // namespace geomatch
