#pragma once
// The inspector's physics tests off the GUI thread: one worker thread runs one recorded shake
// test at a time (ODE draws from one process-wide random generator, so two at once would change
// each other's results). Each view has one slot: a newer job replaces the one queued for its
// slot, and the caller drops results whose id is no longer the one it waits for, so the newest
// request wins. The worker keeps the simulation's hands and objects, made once per model.
#include <Eigen/Core>
#include <array>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/formats/report_file.h"
#include "core/hand/hand_model.h"
#include "core/sim/shake.h"

namespace geomatch::app {

inline constexpr int kShakeSlots = 2;  // the main view and the compare view

struct ShakeJob {
  std::shared_ptr<const HandModel> hand;
  std::shared_ptr<const TriMesh> object;
  std::string object_name;
  Eigen::VectorXd q;  // the pose tested, MultiDex layout
  SimOptions options;
  int index = 0;  // the grasp's index, for the outcome
};

// A recorded test and what the inspector draws and explains from it.
struct Recording {
  ShakeResult result;                          // with frames
  std::vector<PenetratingPoint> penetration;   // hand points inside the object at the start
  // Each of those points' link and place on it, so that they ride with the hand in playback.
  std::vector<int> penetration_link;
  std::vector<Eigen::Vector3d> penetration_local;
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();  // object frame
  double object_radius = 0;                    // m, about the centre of mass
  GraspOutcome outcome;                        // the report's record of this run, quality included
  double newtons_per_cm = 1;                   // the force arrows' scale that suits this recording
  SimOptions options;
  std::string error;                           // the test threw: what it said (nothing else is set)
};

class ShakeRunner {
 public:
  ShakeRunner() = default;
  ~ShakeRunner();  // waits for the running test, drops the queued ones
  ShakeRunner(const ShakeRunner&) = delete;
  ShakeRunner& operator=(const ShakeRunner&) = delete;

  // Queues `job` for view `slot` (0 or 1), replacing one queued there; returns its id (> 0).
  uint64_t Submit(int slot, ShakeJob job);
  struct Finished {
    uint64_t id;
    int slot;
    std::shared_ptr<const Recording> recording;
  };
  // The tests finished since the last call, oldest first.
  std::vector<Finished> TakeFinished();
  bool Idle() const;
  void WaitIdle();

 private:
  void Loop();
  std::shared_ptr<const Recording> Run(const ShakeJob& job);
  struct Queued {
    uint64_t id;
    ShakeJob job;
  };
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::array<std::optional<Queued>, kShakeSlots> queued_;
  bool running_ = false, stop_ = false;
  uint64_t next_id_ = 1;
  std::vector<Finished> finished_;
  std::thread thread_;  // started by the first Submit
  // The worker's own: the simulation's view of each hand and object model it has tested.
  struct Hand;
  struct Object;
  std::map<const HandModel*, std::shared_ptr<Hand>> hands_;
  std::map<std::pair<const TriMesh*, std::string>, std::shared_ptr<Object>> objects_;
};

}  // namespace geomatch::app
