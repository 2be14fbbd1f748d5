#include "core/data/contact_labels.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>

#include "core/common/atomic_file.h"
#include "core/common/error.h"

namespace geomatch {

Eigen::MatrixXf ContactLabels::Map(int num_points) const {
  Eigen::MatrixXf map = Eigen::MatrixXf::Zero(num_points, kNumKeypoints);
  for (int i = 0; i < kNumKeypoints; ++i) {
    if (!in_contact[i]) continue;
    for (int v : proximity[i]) map(v, i) = 1;
  }
  return map;
}

ContactLabels ComputeContactLabels(const KdTree& object, const Eigen::Matrix<double, Eigen::Dynamic, 3>& keypoints,
                                   int m, double threshold) {
  if (keypoints.rows() != kNumKeypoints) {
    throw Error("contact labels need " + std::to_string(kNumKeypoints) + " keypoints, got " +
                std::to_string(keypoints.rows()));
  }
  if (!keypoints.allFinite()) throw Error("contact labels: keypoints have non-finite values");
  if (m < 1 || m > object.Size()) throw Error("contact labels: M must be within 1.." + std::to_string(object.Size()));
  ContactLabels labels;
  for (int i = 0; i < kNumKeypoints; ++i) {
    std::vector<double> d2;
    labels.proximity[i] = object.Nearest(keypoints.row(i).transpose(), m, &d2);
    labels.nearest[i] = labels.proximity[i][0];
    labels.in_contact[i] = std::sqrt(d2[0]) < threshold;
  }
  return labels;
}

namespace {

constexpr char kCacheMagic[8] = {'G', 'M', 'L', 'A', 'B', 'E', 'L', '1'};

void PutInt(std::string* out, int32_t v) { out->append(reinterpret_cast<const char*>(&v), sizeof v); }

// Reads the cache; false on any mismatch or damage (the caller recomputes).
bool ReadCache(const std::filesystem::path& file, const std::string& key, int count, std::vector<ContactLabels>* out) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t at = 0;
  auto take = [&](void* dst, size_t n) {
    if (at + n > bytes.size()) return false;
    std::memcpy(dst, bytes.data() + at, n);
    at += n;
    return true;
  };
  char magic[8];
  int32_t key_size = 0, n = 0;
  if (!take(magic, 8) || std::memcmp(magic, kCacheMagic, 8) != 0 || !take(&key_size, 4) || key_size < 0 ||
      static_cast<size_t>(key_size) > bytes.size() - at || bytes.compare(at, key_size, key) != 0 ||
      key_size != static_cast<int32_t>(key.size())) {
    return false;
  }
  at += key_size;
  if (!take(&n, 4) || n != count) return false;
  out->assign(count, ContactLabels{});
  for (ContactLabels& l : *out) {
    for (int i = 0; i < kNumKeypoints; ++i) {
      int32_t flag = 0, nearest = 0, m = 0;
      if (!take(&flag, 4) || !take(&nearest, 4) || !take(&m, 4) || m < 0 || m > 1 << 20) return false;
      l.in_contact[i] = flag != 0;
      l.nearest[i] = nearest;
      l.proximity[i].resize(m);
      if (!take(l.proximity[i].data(), sizeof(int) * m)) return false;
    }
  }
  return at == bytes.size();
}

}  // namespace

std::vector<ContactLabels> CachedContactLabels(const std::filesystem::path& file, const std::string& key, int count,
                                               const std::function<ContactLabels(int)>& compute, bool* from_cache) {
  static_assert(sizeof(int) == 4, "the cache stores 32-bit vertex indices");
  std::vector<ContactLabels> labels;
  const bool hit = ReadCache(file, key, count, &labels);
  if (from_cache) *from_cache = hit;
  if (hit) return labels;
  labels.clear();
  labels.reserve(count);
  for (int i = 0; i < count; ++i) labels.push_back(compute(i));
  std::string bytes(kCacheMagic, 8);
  PutInt(&bytes, static_cast<int32_t>(key.size()));
  bytes += key;
  PutInt(&bytes, count);
  for (const ContactLabels& l : labels) {
    for (int i = 0; i < kNumKeypoints; ++i) {
      PutInt(&bytes, l.in_contact[i]);
      PutInt(&bytes, l.nearest[i]);
      PutInt(&bytes, static_cast<int32_t>(l.proximity[i].size()));
      bytes.append(reinterpret_cast<const char*>(l.proximity[i].data()), sizeof(int) * l.proximity[i].size());
    }
  }
  try {
    std::filesystem::create_directories(file.parent_path());
    WriteTextAtomically(file, bytes);
  } catch (const std::exception& e) {
    std::cerr << "warning: contact-label cache not written: " << e.what() << "\n";
  }
  return labels;
}

}  // namespace geomatch
