#include "app/inspector/shake_runner.h"

#include <algorithm>

#include "app/inspector/grasp_overlay.h"

#include "core/eval/shake_batch.h"
#include "core/hand/kinematics.h"
#include "core/sim/sim_assets.h"

namespace geomatch::app {

struct ShakeRunner::Hand {
  std::shared_ptr<const HandModel> model;  // what `sim` points at
  SimHand sim;
};

struct ShakeRunner::Object {
  std::shared_ptr<const TriMesh> mesh;
  SimObject sim;
};

namespace {

// The cloud points PenetratingPoints returned, in the cloud's order: the next cloud point at
// the same place is each one's.
void AttachToLinks(const SimHand& hand, const Eigen::VectorXd& q, Recording* r) {
  const auto T = LinkTransforms(*hand.hand, q);
  size_t next = 0;
  for (int i = 0; i < hand.cloud.Size() && next < r->penetration.size(); ++i) {
    const Eigen::Vector3d local = hand.cloud.p_link.row(i).transpose();
    if ((T[hand.cloud.link[i]] * local - r->penetration[next].point).norm() > 1e-9) continue;
    r->penetration_link.push_back(hand.cloud.link[i]);
    r->penetration_local.push_back(local);
    ++next;
  }
  if (next < r->penetration.size()) {  // not expected; then they stay where they started
    r->penetration_link.clear();
    r->penetration_local.clear();
  }
}

}  // namespace

ShakeRunner::~ShakeRunner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    for (auto& q : queued_) q.reset();
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

uint64_t ShakeRunner::Submit(int slot, ShakeJob job) {
  uint64_t id = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    id = next_id_++;
    queued_.at(slot) = Queued{id, std::move(job)};
    if (!thread_.joinable()) thread_ = std::thread([this] { Loop(); });
  }
  wake_.notify_all();
  return id;
}

std::vector<ShakeRunner::Finished> ShakeRunner::TakeFinished() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(finished_, {});
}

bool ShakeRunner::Idle() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !running_ && !queued_[0] && !queued_[1];
}

void ShakeRunner::WaitIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [&] { return !running_ && !queued_[0] && !queued_[1]; });
}

void ShakeRunner::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || queued_[0] || queued_[1]; });
    if (stop_) return;
    // The main view's test first: it is the one being looked at.
    const int slot = queued_[0] ? 0 : 1;
    Queued next = std::move(*queued_[slot]);
    queued_[slot].reset();
    running_ = true;
    lock.unlock();
    std::shared_ptr<const Recording> recording = Run(next.job);
    lock.lock();
    running_ = false;
    finished_.push_back({next.id, slot, std::move(recording)});
    if (!queued_[0] && !queued_[1]) idle_.notify_all();
  }
}

std::shared_ptr<const Recording> ShakeRunner::Run(const ShakeJob& job) {
  auto r = std::make_shared<Recording>();
  r->options = job.options;
  try {
    std::shared_ptr<Hand>& hand = hands_[job.hand.get()];
    if (!hand) hand = std::make_shared<Hand>(Hand{job.hand, PrepareSimHand(*job.hand)});
    std::shared_ptr<Object>& object = objects_[{job.object.get(), job.object_name}];
    if (!object) object = std::make_shared<Object>(Object{job.object, MakeSimObject(job.object_name, *job.object)});
    r->centre_of_mass = object->sim.centre_of_mass;
    r->object_radius = object->sim.radius;
    r->result = RunShakeTest(hand->sim, object->sim, job.q, job.options, /*record=*/true);
    r->penetration = PenetratingPoints(hand->sim, *object->sim.distance, job.q);
    AttachToLinks(hand->sim, job.q, r.get());
    GraspEntry entry;
    entry.hand = job.hand->name();
    entry.object = job.object_name;
    entry.q = job.q;
    r->outcome = OutcomeOf(r->result, job.index, entry);
    AddQuality(r->result, object->sim, job.options, &r->outcome);
    // Strong forces about half the object's radius long: long enough to read, short enough to
    // stay near the object.
    r->newtons_per_cm = ForceScale(r->result, std::clamp(50 * object->sim.radius, 1.0, 4.0));
  } catch (const std::exception& e) {
    r->error = e.what();
  }
  return r;
}

}  // namespace geomatch::app
