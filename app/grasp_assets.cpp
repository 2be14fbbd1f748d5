#include "app/grasp_assets.h"

#include "core/common/error.h"
#include "core/data/grasp_dataset.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/hand_ref.h"
#include "core/hand/kinematics.h"

namespace geomatch::app {

nlohmann::json BatchIdentity(const std::vector<GraspEntry>& grasps, const std::string& source) {
  nlohmann::json all = nlohmann::json::array();
  for (const GraspEntry& g : grasps) all.push_back({g.hand, g.object, std::vector<double>(g.q.data(), g.q.data() + g.q.size())});
  return {{"id", HashText(all.dump())}, {"size", grasps.size()}, {"source", source}};
}

std::string PoseKey(const GraspEntry& g) {
  return g.hand + '\n' + g.object + '\n' + std::string(reinterpret_cast<const char*>(g.q.data()), sizeof(double) * g.q.size());
}

void LoadGraspAssets(const GraspEntry& g, int index, const std::string& file, bool relative_hands, const DataRoot& root,
                     GraspAssets* assets) {
  try {
    if (!assets->hands.count(g.hand)) {
      auto hand = std::make_unique<HandModel>(LoadHand(relative_hands ? ResolveHandRef(g.hand, file) : g.hand, root));
      assets->sim[g.hand] = PrepareSimHand(*hand);
      assets->hands[g.hand] = std::move(hand);
    }
    const HandModel& hand = *assets->hands[g.hand];
    if (g.q.size() != PoseSize(hand)) {
      throw Error("pose has " + std::to_string(g.q.size()) + " values, hand '" + g.hand + "' needs " +
                  std::to_string(PoseSize(hand)));
    }
    CheckPose(hand, g.q);
    if (!assets->objects.count(g.object)) {
      assets->objects.emplace(g.object, MakeSimObject(g.object, LoadMesh(ResolveObject(g.object, root))));
    }
  } catch (const Error& e) {
    ThrowFileError(file, "grasp " + std::to_string(index) + ": " + e.what());
  }
}

}  // namespace geomatch::app
