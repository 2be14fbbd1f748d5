#include "core/common/zip_check.h"
#include "core/common/input_file.h"

#include <zlib.h>

#include <fstream>
#include <iterator>
#include <set>

#include "core/common/error.h"

namespace geomatch {
namespace {

constexpr uint32_t kLocalHeader = 0x04034b50, kCentralHeader = 0x02014b50, kEndOfDirectory = 0x06054b50,
                   kZip64End = 0x06064b50, kZip64Locator = 0x07064b50;
constexpr uint64_t kMax32 = 0xffffffffu;

// Little-endian reads with every offset checked against the buffer: a bad archive throws here.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& what) : b_(bytes), what_(what) {}
  [[noreturn]] void Fail(const std::string& problem) const { throw Error(what_ + ": " + problem); }
  bool Has(uint64_t at, uint64_t n) const { return at <= b_.size() && n <= b_.size() - at; }
  uint64_t Le(uint64_t at, int n, const char* field) const {
    if (!Has(at, n)) Fail(std::string("truncated zip archive (") + field + " past the end of the file)");
    uint64_t v = 0;
    for (int k = n - 1; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b_[at + k]);
    return v;
  }
  std::string_view Span(uint64_t at, uint64_t n, const char* field) const {
    if (!Has(at, n)) Fail(std::string("truncated zip archive (") + field + " past the end of the file)");
    return b_.substr(at, n);
  }
  size_t size() const { return b_.size(); }

 private:
  std::string_view b_;
  const std::string& what_;
};

struct Directory {
  uint64_t entries = 0, offset = 0, size = 0;
};

// The end-of-central-directory record (and its zip64 form, when the 32-bit fields overflow).
Directory FindDirectory(const Reader& r) {
  if (r.size() < 22) r.Fail("not a zip archive (too short)");
  const uint64_t lowest = r.size() > 22 + 0xffff ? r.size() - 22 - 0xffff : 0;
  for (uint64_t at = r.size() - 22;; --at) {
    if (r.Le(at, 4, "end record") == kEndOfDirectory && at + 22 + r.Le(at + 20, 2, "comment") == r.size()) {
      Directory d{r.Le(at + 10, 2, "entry count"), r.Le(at + 16, 4, "directory offset"), r.Le(at + 12, 4, "directory size")};
      if ((d.entries == 0xffff || d.offset == kMax32 || d.size == kMax32) && at >= 20 &&
          r.Le(at - 20, 4, "zip64 locator") == kZip64Locator) {
        const uint64_t end64 = r.Le(at - 12, 8, "zip64 end offset");
        if (r.Le(end64, 4, "zip64 end record") != kZip64End) r.Fail("damaged zip64 end record");
        d = {r.Le(end64 + 32, 8, "entry count"), r.Le(end64 + 48, 8, "directory offset"), r.Le(end64 + 40, 8, "directory size")};
      }
      if (!r.Has(d.offset, d.size)) r.Fail("damaged zip archive (the central directory lies past the end of the file)");
      return d;
    }
    if (at == lowest) break;
  }
  r.Fail("not a zip archive, or truncated (no end-of-directory record)");
}

uint32_t Crc(std::string_view data) {
  return static_cast<uint32_t>(crc32_z(0, reinterpret_cast<const Bytef*>(data.data()), data.size()));
}

// CRC-32 of a raw-deflate stream that must inflate to exactly `size` bytes.
uint32_t InflatedCrc(const Reader& r, std::string_view data, uint64_t size, const std::string& name) {
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) r.Fail("cannot inflate entry '" + name + "'");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(std::min<uint64_t>(data.size(), UINT32_MAX));
  uLong crc = 0;
  uint64_t out = 0;
  unsigned char buffer[1 << 15];
  int status = Z_OK;
  while (status == Z_OK) {
    z.next_out = buffer;
    z.avail_out = sizeof(buffer);
    status = inflate(&z, Z_NO_FLUSH);
    const uint64_t n = sizeof(buffer) - z.avail_out;
    crc = crc32_z(crc, buffer, n);
    out += n;
    if (out > size) break;  // more than recorded: corrupt (and no inflating without end)
  }
  inflateEnd(&z);
  if (status != Z_STREAM_END || out != size) r.Fail("entry '" + name + "' does not inflate to its recorded size: the file is corrupt");
  return static_cast<uint32_t>(crc);
}

// One central-directory entry at `at`: checks its data and returns where the next entry starts.
uint64_t CheckEntry(const Reader& r, uint64_t at, std::vector<ZipEntryCheck>& out) {
  if (r.Le(at, 4, "directory entry") != kCentralHeader) r.Fail("damaged central directory (entry " + std::to_string(out.size()) + ")");
  const uint64_t method = r.Le(at + 10, 2, "method");
  ZipEntryCheck e;
  e.crc = static_cast<uint32_t>(r.Le(at + 16, 4, "crc"));
  uint64_t packed = r.Le(at + 20, 4, "size"), size = r.Le(at + 24, 4, "size");
  const uint64_t name_len = r.Le(at + 28, 2, "name"), extra_len = r.Le(at + 30, 2, "extra"),
                 comment_len = r.Le(at + 32, 2, "comment");
  uint64_t local = r.Le(at + 42, 4, "offset");
  e.name = std::string(r.Span(at + 46, name_len, "entry name"));
  // zip64: the fields that overflowed 32 bits follow in the 0x0001 extra block, in this order.
  for (uint64_t x = at + 46 + name_len, end = x + extra_len; x + 4 <= end;) {
    const uint64_t tag = r.Le(x, 2, "extra"), len = r.Le(x + 2, 2, "extra");
    if (tag == 1) {
      uint64_t f = x + 4;
      for (uint64_t* field : {&size, &packed, &local}) {
        if (*field == kMax32 && f + 8 <= x + 4 + len) *field = r.Le(f, 8, "zip64 field"), f += 8;
      }
    }
    x += 4 + len;
  }
  if (r.Le(local, 4, "local header") != kLocalHeader) r.Fail("entry '" + e.name + "' has no local header where the directory says");
  const uint64_t data_at = local + 30 + r.Le(local + 26, 2, "local name") + r.Le(local + 28, 2, "local extra");
  const std::string_view data = r.Span(data_at, packed, "entry data");
  uint32_t crc = 0;
  if (method == 0) {
    if (packed != size) r.Fail("stored entry '" + e.name + "' has two sizes");
    crc = Crc(data);
  } else if (method == 8) {
    crc = InflatedCrc(r, data, size, e.name);
  } else {
    r.Fail("entry '" + e.name + "' uses zip method " + std::to_string(method) + " (only stored and deflated are read)");
  }
  if (crc != e.crc) r.Fail("entry '" + e.name + "' fails its CRC-32 check: the file is corrupt");
  e.size = size;
  out.push_back(std::move(e));
  return at + 46 + name_len + extra_len + comment_len;
}

}  // namespace

bool LooksLikeZip(std::string_view head) { return head.size() >= 4 && head.substr(0, 4) == std::string_view("PK\x03\x04", 4); }

std::vector<ZipEntryCheck> VerifyZipBytes(std::string_view bytes, const std::string& what) {
  const Reader r(bytes, what);
  const Directory d = FindDirectory(r);
  std::vector<ZipEntryCheck> entries;
  std::set<std::string> names;
  uint64_t at = d.offset;
  for (uint64_t k = 0; k < d.entries; ++k) {
    if (at >= d.offset + d.size) r.Fail("damaged central directory (fewer entries than its count)");
    at = CheckEntry(r, at, entries);
    if (!names.insert(entries.back().name).second) r.Fail("entry '" + entries.back().name + "' appears twice");
  }
  if (entries.empty()) r.Fail("empty zip archive");
  return entries;
}

std::vector<ZipEntryCheck> VerifyZipArchive(const std::filesystem::path& path, const std::string& context) {
  CheckInputFile(path, kMaxBinaryInputBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowFileError(path, "cannot open");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) ThrowFileError(path, "cannot read");
  return VerifyZipBytes(bytes, context.empty() ? path.string() : path.string() + ": " + context);
}

}  // namespace geomatch
