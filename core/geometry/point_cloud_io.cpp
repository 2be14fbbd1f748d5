#include "core/geometry/point_cloud_io.h"
#include "core/common/input_file.h"

#include <array>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/sanity.h"

namespace geomatch {
namespace {

std::string Extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void CheckFinite(const std::filesystem::path& path, const PointCloud& cloud) {
  if (!cloud.points.allFinite() || !cloud.normals.allFinite()) {
    ThrowFileError(path, "point cloud has non-finite (NaN/Inf) values");
  }
  if (!SaneCoordinates(cloud.points)) {
    ThrowFileError(path, "point cloud has points over " + std::to_string(int(kMaxCoordinate)) + " m from the origin");
  }
}

struct PlyHeader {
  bool binary = false;
  bool more_elements = false;  // elements after the vertices (faces, ...): data follows them
  long vertex_count = -1;
  std::vector<std::pair<std::string, int>> properties;  // name, byte size (binary)
};

PlyHeader ReadPlyHeader(const std::filesystem::path& path, std::istream& in) {
  PlyHeader header;
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) ThrowFileError(path, "not a PLY file");
  bool in_vertex = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") {
      if (header.vertex_count < 0) ThrowFileError(path, "PLY header has no vertex element");
      return header;
    }
    if (key == "format") {
      std::string fmt;
      words >> fmt;
      if (fmt == "binary_little_endian") {
        header.binary = true;
      } else if (fmt != "ascii") {
        ThrowFileError(path, "unsupported PLY format '" + fmt + "'");
      }
    } else if (key == "element") {
      std::string name;
      long count = -1;
      words >> name >> count;
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (count < 0) ThrowFileError(path, "bad PLY vertex count");
        header.vertex_count = count;
      } else if (header.vertex_count < 0) {
        ThrowFileError(path, "PLY elements before 'vertex' are not supported");
      } else {
        header.more_elements = true;
      }
    } else if (key == "property" && in_vertex) {
      std::string type, name;
      words >> type >> name;
      static const std::map<std::string, int> kSizes = {
          {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}, {"uchar", 1},
          {"uint8", 1}, {"char", 1},    {"int8", 1},   {"short", 2},   {"ushort", 2},
          {"int", 4},   {"uint", 4},    {"int32", 4},  {"uint32", 4}};
      auto it = kSizes.find(type);
      if (it == kSizes.end()) ThrowFileError(path, "unsupported PLY property type '" + type + "'");
      header.properties.emplace_back(name, it->second);
    }
  }
  ThrowFileError(path, "PLY header is not terminated by end_header");
}

PointCloud ReadPly(const std::filesystem::path& path) {
  CheckInputFile(path, kMaxBinaryInputBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowFileError(path, "cannot open point cloud file");
  const PlyHeader header = ReadPlyHeader(path, in);
  std::map<std::string, int> column;
  for (size_t i = 0; i < header.properties.size(); ++i) column[header.properties[i].first] = i;
  for (const char* name : {"x", "y", "z"}) {
    if (!column.count(name)) ThrowFileError(path, std::string("PLY vertex has no '") + name + "'");
  }
  const bool has_normals = column.count("nx") && column.count("ny") && column.count("nz");
  // Every vertex takes at least a byte: a count beyond the data is refused before anything is
  // allocated for it (a huge count would otherwise exhaust memory).
  const std::streamoff data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff data_bytes = in.tellg() - data_start;
  in.seekg(data_start);
  if (header.vertex_count > data_bytes) {
    ThrowFileError(path, "PLY header counts " + std::to_string(header.vertex_count) + " vertices, but only " +
                             std::to_string(data_bytes) + " bytes of data follow it");
  }
  PointCloud cloud;
  cloud.points.resize(header.vertex_count, 3);
  if (has_normals) cloud.normals.resize(header.vertex_count, 3);
  std::vector<double> row(header.properties.size());
  for (long v = 0; v < header.vertex_count; ++v) {
    for (size_t p = 0; p < header.properties.size(); ++p) {
      if (header.binary) {
        const int size = header.properties[p].second;
        char bytes[8];
        if (!in.read(bytes, size)) ThrowFileError(path, "PLY data truncated at vertex " + std::to_string(v));
        if (size == 4) {
          float f;
          std::memcpy(&f, bytes, 4);
          row[p] = f;
        } else if (size == 8) {
          std::memcpy(&row[p], bytes, 8);
        } else {
          row[p] = 0;  // integer side properties (colours) are ignored
        }
      } else if (!(in >> row[p])) {
        ThrowFileError(path, "PLY data truncated or malformed at vertex " + std::to_string(v));
      }
    }
    cloud.points.row(v) << row[column["x"]], row[column["y"]], row[column["z"]];
    if (has_normals) cloud.normals.row(v) << row[column["nx"]], row[column["ny"]], row[column["nz"]];
  }
  // More data than the header counts is a file the header misdescribes, not points to drop.
  if (!header.more_elements) {
    if (!header.binary) in >> std::ws;
    if (in.peek() != std::char_traits<char>::eof()) {
      ThrowFileError(path, "PLY has data after the " + std::to_string(header.vertex_count) +
                               " vertices its header counts");
    }
  }
  return cloud;
}

PointCloud ReadXyz(const std::filesystem::path& path) {
  CheckInputFile(path, kMaxTextInputBytes);
  std::ifstream in(path);
  if (!in) ThrowFileError(path, "cannot open point cloud file");
  std::vector<std::array<double, 6>> rows;
  int width = -1;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::array<double, 6> values{};
    int n = 0;
    std::string word;
    while (words >> word) {
      if (n == 6) ThrowFileError(path, "line " + std::to_string(line_no) + ": more than 6 values");
      try {
        size_t used = 0;
        values[n] = std::stod(word, &used);
        if (used != word.size()) throw std::invalid_argument(word);
      } catch (const std::exception&) {
        ThrowFileError(path, "line " + std::to_string(line_no) + ": not a number '" + word + "'");
      }
      ++n;
    }
    if (n == 0) continue;
    if (n != 3 && n != 6) {
      ThrowFileError(path, "line " + std::to_string(line_no) + ": expected 3 or 6 values, got " +
                               std::to_string(n));
    }
    if (width >= 0 && n != width) {
      ThrowFileError(path, "line " + std::to_string(line_no) + ": inconsistent column count");
    }
    width = n;
    rows.push_back(values);
  }
  PointCloud cloud;
  cloud.points.resize(rows.size(), 3);
  if (width == 6) cloud.normals.resize(rows.size(), 3);
  for (size_t i = 0; i < rows.size(); ++i) {
    cloud.points.row(i) << rows[i][0], rows[i][1], rows[i][2];
    if (width == 6) cloud.normals.row(i) << rows[i][3], rows[i][4], rows[i][5];
  }
  return cloud;
}

}  // namespace

PointCloud ReadPointCloud(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) ThrowFileError(path, "point cloud file not found");
  const std::string ext = Extension(path);
  PointCloud cloud;
  if (ext == ".ply") {
    cloud = ReadPly(path);
  } else if (ext == ".xyz" || ext == ".txt") {
    cloud = ReadXyz(path);
  } else {
    ThrowFileError(path, "unknown point cloud format '" + ext + "' (use .ply or .xyz)");
  }
  if (cloud.Size() == 0) ThrowFileError(path, "point cloud is empty");
  CheckFinite(path, cloud);
  return cloud;
}

void WritePointCloud(const std::filesystem::path& path, const PointCloud& cloud) {
  const std::string ext = Extension(path);
  const bool normals = cloud.HasNormals();
  if (ext == ".ply") {
    WriteFileAtomically(path, [&](std::ostream& out) {
      out << "ply\nformat binary_little_endian 1.0\ncomment written by geomatch\n"
          << "element vertex " << cloud.Size() << "\n"
          << "property float x\nproperty float y\nproperty float z\n";
      if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
      out << "end_header\n";
      for (int i = 0; i < cloud.Size(); ++i) {
        float v[6];
        for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(cloud.points(i, k));
        for (int k = 0; normals && k < 3; ++k) v[3 + k] = static_cast<float>(cloud.normals(i, k));
        out.write(reinterpret_cast<const char*>(v), (normals ? 6 : 3) * sizeof(float));
      }
    });
  } else if (ext == ".xyz" || ext == ".txt") {
    WriteFileAtomically(path, [&](std::ostream& out) {
      out << std::setprecision(9);
      for (int i = 0; i < cloud.Size(); ++i) {
        out << cloud.points(i, 0) << ' ' << cloud.points(i, 1) << ' ' << cloud.points(i, 2);
        if (normals) {
          out << ' ' << cloud.normals(i, 0) << ' ' << cloud.normals(i, 1) << ' '
              << cloud.normals(i, 2);
        }
        out << '\n';
      }
    });
  } else {
    ThrowFileError(path, "unknown point cloud format '" + ext + "' (use .ply or .xyz)");
  }
}

}  // namespace geomatch
