#include "core/model/multidex_pickle.h"
#include "core/common/input_file.h"

#include <torch/serialize.h>
#include <torch/torch.h>

#include <fstream>
#include <iterator>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/zip_check.h"

namespace geomatch {
namespace fs = std::filesystem;

namespace {

std::vector<char> ReadBytes(const fs::path& path) {
  CheckInputFile(path, kMaxBinaryInputBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowFileError(path, "cannot open");
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

c10::IValue Unpickle(const fs::path& path) {
  const std::vector<char> bytes = ReadBytes(path);
  if (bytes.empty()) ThrowFileError(path, "is empty");
  // torch.save's zip format records a CRC-32 per entry: a damaged file is refused here, not
  // unpickled into wrong numbers (the older, non-zip format has no checksums to check).
  const std::string_view view(bytes.data(), bytes.size());
  if (LooksLikeZip(view)) VerifyZipBytes(view, path.string());
  try {
    return torch::pickle_load(bytes);
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    what = what.substr(0, what.find('\n'));
    // Python writes a one-entry dict with SETITEM (0x73, 's'), which LibTorch 1.13 does not know.
    if (what.find("0x73") != std::string::npos || what.find("opcode") != std::string::npos) {
      ThrowFileError(path, "LibTorch cannot unpickle it (" + what +
                               "); a dict with exactly one entry is a known cause: re-save it with two or more");
    }
    ThrowFileError(path, "is not a PyTorch pickle LibTorch can read (" + what + ")");
  } catch (const std::exception& e) {
    ThrowFileError(path, std::string("is not a PyTorch pickle LibTorch can read (") + e.what() + ")");
  }
}

Eigen::MatrixXd TensorToMatrix(const torch::Tensor& t, const std::string& where, int cols) {
  if (!t.is_floating_point()) throw Error(where + ": expected a floating-point tensor, got " + std::string(t.dtype().name()));
  torch::Tensor d = t.to(torch::kCPU, torch::kFloat64).contiguous();
  if (cols == 0) d = d.reshape({-1, 1});
  if (d.dim() != 2 || (cols > 0 && d.size(1) != cols)) {
    throw Error(where + ": expected a tensor of shape [N, " + std::to_string(cols) + "], got " +
                std::to_string(t.dim()) + "-D " + c10::str(t.sizes()));
  }
  Eigen::MatrixXd m(d.size(0), d.size(1));
  const auto a = d.accessor<double, 2>();
  for (int64_t i = 0; i < d.size(0); ++i)
    for (int64_t j = 0; j < d.size(1); ++j) m(i, j) = a[i][j];
  return m;
}

const c10::IValue* Find(const c10::Dict<c10::IValue, c10::IValue>& dict, const std::string& key) {
  for (const auto& entry : dict) {
    if (entry.key().isString() && entry.key().toStringRef() == key) return &entry.value();
  }
  return nullptr;
}

void WriteBytes(const fs::path& path, const std::vector<char>& bytes) {
  WriteFileAtomically(path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

}  // namespace

std::string HashFile(const fs::path& path) {
  const std::vector<char> bytes = ReadBytes(path);
  return HashText(std::string(bytes.begin(), bytes.end()));
}

MultiDexSet ReadMultiDex(const fs::path& grasps_file, const fs::path& clouds_file) {
  MultiDexSet set;
  const c10::IValue top = Unpickle(grasps_file);
  const std::string g = grasps_file.string();
  if (!top.isGenericDict()) throw Error(g + ": expected a dict {'info', 'metadata'}, got " + top.tagKind());
  const c10::IValue* metadata = Find(top.toGenericDict(), "metadata");
  if (!metadata) throw Error(g + ": has no 'metadata' entry (not a MultiDex grasps file)");
  if (!metadata->isList()) throw Error(g + ": 'metadata' is a " + metadata->tagKind() + ", expected a list");
  const auto list = metadata->toListRef();
  for (size_t k = 0; k < list.size(); ++k) {
    const std::string where = g + ": metadata[" + std::to_string(k) + "]";
    std::vector<c10::IValue> items;
    if (list[k].isTuple()) {
      items = list[k].toTupleRef().elements().vec();
    } else if (list[k].isList()) {
      items = list[k].toListRef().vec();
    }
    if (items.size() != 3 || !items[0].isTensor() || !items[1].isString() || !items[2].isString()) {
      throw Error(where + ": expected (q tensor, object name, robot name), got a " + list[k].tagKind());
    }
    MultiDexGrasp grasp;
    grasp.q = TensorToMatrix(items[0].toTensor(), where + " q", 0).col(0);
    grasp.object = items[1].toStringRef();
    grasp.robot = items[2].toStringRef();
    set.grasps.push_back(std::move(grasp));
  }
  const c10::IValue clouds = Unpickle(clouds_file);
  const std::string c = clouds_file.string();
  if (!clouds.isGenericDict()) throw Error(c + ": expected a dict {object name: Tensor[N, 3]}, got " + clouds.tagKind());
  for (const auto& entry : clouds.toGenericDict()) {
    if (!entry.key().isString() || !entry.value().isTensor()) {
      throw Error(c + ": expected entries object name -> tensor, got " + entry.key().tagKind() + " -> " +
                  entry.value().tagKind());
    }
    const std::string name = entry.key().toStringRef();
    set.clouds[name] = TensorToMatrix(entry.value().toTensor(), c + ": '" + name + "'", 3);
  }
  return set;
}

void WriteMultiDex(const MultiDexSet& set, const fs::path& grasps_file, const fs::path& clouds_file) {
  c10::impl::GenericList metadata(c10::AnyType::get());
  // robot -> object -> count, in the layout of MultiDex's 'info'.
  std::map<std::string, std::map<std::string, int64_t>> counts;
  for (const MultiDexGrasp& grasp : set.grasps) {
    const torch::Tensor q = torch::from_blob(const_cast<double*>(grasp.q.data()), {grasp.q.size()}, torch::kFloat64)
                                .to(torch::kFloat32);
    metadata.push_back(c10::ivalue::Tuple::create({q, grasp.object, grasp.robot}));
    ++counts[grasp.robot][grasp.object];
  }
  c10::impl::GenericDict info(c10::StringType::get(), c10::AnyType::get());
  for (const auto& [robot, per_object] : counts) {
    c10::impl::GenericDict objects(c10::StringType::get(), c10::IntType::get());
    int64_t total = 0, upper = 0;
    for (const auto& [object, n] : per_object) {
      objects.insert(object, n);
      total += n;
      upper = std::max(upper, n);
    }
    c10::impl::GenericDict entry(c10::StringType::get(), c10::AnyType::get());
    entry.insert("num_total", total);
    entry.insert("num_upper_object", upper);
    entry.insert("num_per_object", objects);
    info.insert(robot, entry);
  }
  c10::impl::GenericDict top(c10::StringType::get(), c10::AnyType::get());
  top.insert("info", info);
  top.insert("metadata", metadata);

  c10::impl::GenericDict clouds(c10::StringType::get(), c10::TensorType::get());
  for (const auto& [name, points] : set.clouds) {
    torch::Tensor t = torch::empty({points.rows(), 3}, torch::kFloat32);
    auto a = t.accessor<float, 2>();
    for (Eigen::Index i = 0; i < points.rows(); ++i)
      for (int j = 0; j < 3; ++j) a[i][j] = static_cast<float>(points(i, j));
    clouds.insert(name, t);
  }
  WriteBytes(grasps_file, torch::pickle_save(top));
  WriteBytes(clouds_file, torch::pickle_save(clouds));
}

}  // namespace geomatch
