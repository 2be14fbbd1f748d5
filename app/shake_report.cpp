#include "app/shake_report.h"

#include "core/hand/hand_cloud.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake.h"
#include "core/sim/sim_assets.h"

namespace geomatch::app {

int ShakeAndReport(const HandModel& hand, const TriMesh& mesh, const std::string& object,
                   const std::vector<Eigen::VectorXd>& poses, const std::vector<std::string>& labels, std::ostream& out) {
  const SimHand sim_hand = PrepareSimHand(hand);
  const SimObject sim_object = MakeSimObject(object, mesh);
  int held = 0;
  for (size_t g = 0; g < poses.size(); ++g) {
    const ShakeResult r = RunShakeTest(sim_hand, sim_object, poses[g]);
    held += r.success;
    out << "  " << labels[g] << ": " << (r.success ? "held" : "failed: " + r.failure) << "\n";
  }
  out << "shake test: " << held << "/" << poses.size() << " held\n";
  return held;
}

}  // namespace geomatch::app
