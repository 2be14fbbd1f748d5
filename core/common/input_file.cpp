#include "core/common/input_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/common/error.h"

namespace geomatch {
namespace {

// What a file that is not a regular file is, in words.
std::string KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string Size(size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

}  // namespace

void CheckInputFile(const std::filesystem::path& path, size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    ThrowFileError(path, errno == ENOENT ? "not found" : std::string("cannot read: ") + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) ThrowFileError(path, "is a folder, not a file");
  if (!S_ISREG(st.st_mode)) ThrowFileError(path, "is " + KindOf(st.st_mode) + ", not a regular file");
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    ThrowFileError(path, "is larger than the " + Size(max_bytes) + " an input may have");
  }
}

std::string ReadInputFile(const std::filesystem::path& path, size_t max_bytes) {
  CheckInputFile(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowFileError(path, std::string("cannot open file: ") + std::strerror(errno));
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes) ThrowFileError(path, "is larger than the " + Size(max_bytes) + " an input may have");
  }
  if (in.bad()) ThrowFileError(path, "read failed");
  return text;
}

void CheckReplaceable(const std::filesystem::path& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return;  // missing: fine
  if (S_ISLNK(st.st_mode) && ::stat(path.c_str(), &st) != 0) return;  // a dangling link is replaced
  if (S_ISDIR(st.st_mode)) ThrowFileError(path, "is a folder, not a file to write");
  if (!S_ISREG(st.st_mode)) {
    ThrowFileError(path, "is " + KindOf(st.st_mode) + ": only a regular file or a new path can be written");
  }
}

}  // namespace geomatch
