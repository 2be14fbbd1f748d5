// libFuzzer targets for every loader of outside input (issue 27), one program per loader, chosen
// by GEOMATCH_FUZZ_TARGET at compile time. Each input is written to a file (the loaders read
// files, as the commands do) and loaded. A geomatch::Error is the expected answer to bad input;
// any other exception would reach the CLI as "internal error", so it aborts, like a crash or a
// sanitizer report. Without libFuzzer (GEOMATCH_FUZZ_DRIVER) the same code runs the files named
// on the command line: the regression corpus under tests/fuzz/regressions, run by ctest.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include "core/common/error.h"
#include "core/common/zip_check.h"
#include "core/data/catalog.h"
#include "core/data/grasp_dataset.h"
#include "core/eval/grasp_eval.h"
#include "core/formats/contacts_file.h"
#include "core/formats/grasps_file.h"
#include "core/formats/likelihood_maps_file.h"
#include "core/formats/pose_file.h"
#include "core/formats/report_file.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/point_cloud_io.h"
#include "core/hand/hand_model.h"
#include "core/hand/hand_profile.h"
#include "core/hand/keypoints.h"

namespace fs = std::filesystem;
using namespace geomatch;

namespace {

const fs::path& Scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("geomatch-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d / "ds" / "grasps");
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("geomatch-fuzz-" + std::to_string(::getpid())), ec);
    });
    return d;
  }();
  return dir;
}

fs::path WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const fs::path path = Scratch() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), size);
  return path;
}

const HandModel& Gripper() {  // the hand that keypoint and pose files are read against
  static const HandModel hand = LoadHand("gripper2", DataRoot{});
  return hand;
}

// The JSON inputs share one fuzzer: the first byte picks the reader, the rest is the file.
void LoadJson(const uint8_t* data, size_t size) {
  if (size == 0) return;
  const fs::path path = WriteInput("input.json", data + 1, size - 1);
  switch (data[0] % 8) {
    case 0: ReadGraspsFile(path); break;
    case 1: ReadContacts(path); break;
    case 2: ReadLikelihoodMaps(path); break;
    case 3: ReadReport(path); break;
    case 4: LoadKeypoints(path, Gripper()); break;
    case 5: ReadPose(path, Gripper()); break;
    case 6: LoadHandProfile(path); break;
    case 7: fs::copy_file(path, Scratch() / "ds" / "manifest.json", fs::copy_options::overwrite_existing);
            ReadManifest(Scratch() / "ds");
            break;
  }
}

void Load(const uint8_t* data, size_t size) {
  const std::string target = GEOMATCH_FUZZ_TARGET;
  if (target == "urdf") {
    HandModel::Load(WriteInput("hand.urdf", data, size), "fuzz");
  } else if (target == "obj" || target == "stl") {
    LoadMesh(WriteInput("mesh." + target, data, size));
  } else if (target == "ply") {
    ReadPointCloud(WriteInput("cloud.ply", data, size));
  } else if (target == "json") {
    LoadJson(data, size);
  } else if (target == "jsonl") {
    static const bool manifest = [] {  // a data set of gripper2 on the built-in shapes
      Manifest m;
      ManifestHand& hand = m.hands["gripper2"];
      hand.dof = Gripper().NumDof();
      for (int d = 0; d < hand.dof; ++d) hand.joints.push_back(Gripper().joints()[Gripper().DofJoint(d)].name);
      hand.keypoints = nlohmann::json::object();
      hand.keypoints_hash = HashText(hand.keypoints.dump());
      for (const char* object : {"box", "sphere", "cylinder", "torus"}) m.objects[object].cloud = std::string("clouds/") + object + ".ply";
      UpdateManifest(Scratch() / "ds", m);
      return true;
    }();
    (void)manifest;
    { RecordWriter reader(WriteInput("ds/grasps/gripper2.jsonl", data, size)); }  // reads, repairs a torn tail
    GraspDataset::Open(Scratch() / "ds");  // every record checked against the manifest and the others
  } else if (target == "zip") {
    VerifyZipBytes(std::string_view(reinterpret_cast<const char*>(data), size), "input.pt");
  } else {
    std::cerr << "fuzz: unknown target " << target << "\n";
    std::abort();
  }
}

}  // namespace

// "" when the input loads, else the one-line error a user would get. Anything but a
// geomatch::Error would reach the CLI as "internal error": that aborts, like a crash.
std::string Outcome(const uint8_t* data, size_t size) {
  try {
    Load(data, size);
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    std::cerr << "fuzz: not a geomatch::Error (an \"internal error\" in the CLI): " << e.what() << "\n";
    std::abort();
  }
  return "";
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Outcome(data, size);
  return 0;
}

#ifdef GEOMATCH_FUZZ_DRIVER
// Runs every input file in the folders given once, as libFuzzer would. An input X with a file
// X.expect beside it must give an error containing that text (one line; the scratch folder's
// path left out of the message), or load if it says "ok".
int main(int argc, char** argv) {
  int runs = 0, failures = 0;
  for (int i = 1; i < argc; ++i) {
    for (const auto& entry : fs::directory_iterator(argv[i])) {
      const fs::path file = entry.path();
      if (file.extension() == ".expect") continue;
      std::ifstream in(file, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::string got = Outcome(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
      const std::string scratch = Scratch().string() + "/";  // messages name the scratch files relative to it
      for (size_t at; (at = got.find(scratch)) != std::string::npos;) got.erase(at, scratch.size());
      ++runs;
      if (std::getenv("GEOMATCH_FUZZ_VERBOSE")) std::cout << file.filename().string() << ": " << (got.empty() ? "ok" : got) << "\n";
      std::ifstream expect_file(file.string() + ".expect");
      std::string expect;
      if (!std::getline(expect_file, expect)) continue;  // a fuzz finding: not crashing is the test
      const bool ok = expect == "ok" ? got.empty() : !got.empty() && got.find(expect) != std::string::npos &&
                                                         got.find('\n') == std::string::npos;
      if (!ok) {
        std::cerr << file.string() << ": expected " << (expect == "ok" ? "no error" : "'" + expect + "'") << ", got '"
                  << got << "'\n";
        ++failures;
      }
    }
  }
  std::cout << "fuzz " << GEOMATCH_FUZZ_TARGET << ": " << runs << " input(s), " << failures << " unexpected\n";
  return runs > 0 && failures == 0 ? 0 : 1;
}
#endif
