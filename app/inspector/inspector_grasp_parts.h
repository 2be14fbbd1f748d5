#pragma once
// InspectorState's private parts for grasps (inspector_grasps.cpp and inspector_scene.cpp): the
// table's source and the compare view.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/inspector/inspector_state.h"
#include "core/formats/grasps_file.h"
#include "core/formats/report_file.h"

namespace geomatch::app {

struct InspectorState::GraspSource {
  std::filesystem::path file, report_file;  // file: a grasps file or a data-set folder
  bool dataset = false;
  std::vector<GraspEntry> entries;                    // hand: what LoadHand takes
  std::vector<std::optional<GraspOutcome>> outcomes;  // per entry: its test record, when known
  std::string protocol = "gendexgrasp", engine = "ode";
  std::vector<std::string> settings;  // the report's --set numbers
  SimOptions options;                 // the test above
  struct DatasetKey {
    std::string hand, object;  // the data set's names
    int kept = 0;              // position among the kept grasps of that hand on that object
  };
  std::vector<DatasetKey> dataset_keys;  // per entry, for a data set
};

struct InspectorState::CompareView {
  int row = -1;
  Engine engine = Engine::kOde;
  std::shared_ptr<const HandModel> hand;
  std::shared_ptr<const HandDrawable> drawable;
  std::shared_ptr<const TriMesh> mesh;
  std::shared_ptr<const render::MeshGeometry> object;
  Eigen::VectorXd q;
  SimOptions options;
  std::shared_ptr<const Recording> recording;
  uint64_t request = 0;  // the background test it waits for (0: none)
  std::string error;
};

}  // namespace geomatch::app
