// geomatch.predict: GeoMatch's grasps from a trained model, run by geomatch-learn in a child
// process so that importing geomatch never loads LibTorch (~0.5 s and 160 MB).
#include <dlfcn.h>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/subprocess.h"
#include "core/formats/grasps_file.h"
#include "python/py_arrays.h"

namespace geomatch::python {
namespace {

namespace fs = std::filesystem;

// geomatch-learn: `program` if given, else $GEOMATCH_LEARN, else beside the build tree's module
// (build/python/../app), else on PATH.
fs::path LearnProgram(const std::string& program) {
  if (!program.empty()) return program;
  if (const char* env = std::getenv("GEOMATCH_LEARN")) return env;
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&LearnProgram), &info) && info.dli_fname) {
    const fs::path beside = fs::path(info.dli_fname).parent_path().parent_path() / "app" / "geomatch-learn";
    if (fs::exists(beside)) return beside;
  }
  return "geomatch-learn";
}

// Runs the program with `args`; on failure throws its last line of output.
void Run(const fs::path& program, const std::vector<std::string>& args, const fs::path& log) {
  bool ok = false;
  try {
    ok = RunProgram(program, args, log, /*stderr_to_log=*/true).ok();
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + " (set GEOMATCH_LEARN)");
  }
  if (ok) return;
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.find('\r') == std::string::npos) last = line;
  }
  const std::string prefix = "geomatch-learn: error: ";
  if (last.rfind(prefix, 0) == 0) last = last.substr(prefix.size());
  throw Error(last.empty() ? program.string() + " failed" : last);
}

py::dict EntryDict(const GraspEntry& g) {
  py::dict d;
  d["hand"] = g.hand;
  d["object"] = g.object;
  d["q"] = ToArray(g.q);
  if (g.rank) d["rank"] = *g.rank;
  if (g.candidate) d["candidate"] = *g.candidate;
  if (g.contacts) d["contacts"] = ToArray(Eigen::MatrixXd(*g.contacts));
  if (g.likelihoods) d["likelihoods"] = ToArray(std::vector<double>(g.likelihoods->begin(), g.likelihoods->end()));
  if (g.flags) d["flags"] = std::vector<bool>(g.flags->begin(), g.flags->end());
  if (g.ik_max_error) d["ik_max_error"] = *g.ik_max_error;
  return d;
}

py::list Predict(const std::string& model, const std::string& hand, const std::string& object,
                 const std::vector<int>& ranks, int candidates, uint64_t seed, bool unseen_hand,
                 const std::optional<std::string>& data, const std::string& program) {
  if (ranks.empty()) throw Error("ranks needs at least one rank");
  std::string topk;
  for (int r : ranks) topk += (topk.empty() ? "" : ",") + std::to_string(r);
  char dir_template[] = "/tmp/geomatch-predict-XXXXXX";
  if (!::mkdtemp(dir_template)) throw Error(std::string("cannot make a temporary folder: ") + std::strerror(errno));
  const fs::path dir(dir_template), out = dir / "grasps.json";
  std::vector<std::string> args = {"predict", "--model", model, "--hand", hand, "--object", object, "--topk", topk,
                                   "--candidates", std::to_string(candidates), "--seed", std::to_string(seed), "-o",
                                   out.string()};
  if (unseen_hand) args.push_back("--unseen-hand");
  if (data) args.insert(args.end(), {"--data", *data});
  std::vector<GraspEntry> grasps;
  try {
    {
      py::gil_scoped_release release;
      Run(LearnProgram(program), args, dir / "log.txt");
    }
    grasps = ReadGrasps(out);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    throw;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  py::list result;
  for (const GraspEntry& g : grasps) result.append(EntryDict(g));
  return result;
}

}  // namespace

void BindPredict(py::module_& m) {
  m.def("predict", &Predict, py::arg("model"), py::arg("hand"), py::arg("object"),
        py::arg("ranks") = std::vector<int>{0, 20, 50, 100}, py::arg("candidates") = 1, py::arg("seed") = 0,
        py::arg("unseen_hand") = false, py::arg("data") = py::none(), py::arg("program") = "",
        "GeoMatch grasps from a checkpoint (geomatch predict in a child process, so LibTorch stays out of "
        "this one): a list of dicts with q, rank, contacts, likelihoods, flags");
}

}  // namespace geomatch::python
