#pragma once
// MultiDex interchange. MultiDex (the GenDexGrasp data set GeoMatch trained on) ships two PyTorch
// pickles:
//   <grasps>.pt             {'info': {robot: {'num_total', 'num_upper_object', 'num_per_object'}},
//                            'metadata': [(q: Tensor[9 + dof], object: str, robot: str), ...]}
//   object_point_clouds.pt  {object: Tensor[2048, 3]}
// q is in the MultiDex layout our records use. This header is the LibTorch-free half: the
// contents as plain values and their conversion to and from a data-set folder (grasp_dataset.h).
// Reading and writing the pickles is core/model/multidex_pickle.h.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/data/catalog.h"
#include "core/data/grasp_dataset.h"
#include "core/geometry/point_cloud.h"

namespace geomatch {

struct MultiDexGrasp {
  Eigen::VectorXd q;
  std::string object, robot;
};

struct MultiDexSet {
  std::vector<MultiDexGrasp> grasps;
  std::map<std::string, Points> clouds;  // object -> N x 3 in the object's frame
};

struct ImportReport {
  std::map<std::string, int> grasps_per_hand;
  int objects = 0;
  int mesh_normals = 0;       // objects whose normals came from their mesh in the data root
  int estimated_normals = 0;  // objects whose normals were estimated from the cloud
};

// Writes the data set folder `out` (which must not exist yet) from `set`: hands are loaded from
// `root` by their MultiDex names with their default keypoint files, every grasp is a kept record.
// Object normals come from the object's mesh when `root` has it and the cloud lies on it, else
// from the cloud (EstimateNormals). `source` names the input in errors and the manifest;
// `source_hash` identifies its contents. The folder appears complete or not at all.
ImportReport ImportMultiDex(const MultiDexSet& set, const std::string& source, const std::string& source_hash,
                            const DataRoot& root, const std::filesystem::path& out);

// The kept grasps of `dataset` (of `hands`, if not empty) and their object clouds.
MultiDexSet ExportMultiDex(const GraspDataset& dataset, const std::vector<std::string>& hands = {});

}  // namespace geomatch
