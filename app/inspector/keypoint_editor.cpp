#include "app/inspector/keypoint_editor.h"

#include "core/common/error.h"

namespace geomatch::app {
namespace {

bool Same(const std::optional<LinkPoint>& a, const std::optional<LinkPoint>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || (a->link == b->link && a->p_link == b->p_link);
}

void CheckSlot(int slot) {
  if (slot < 0 || slot >= kNumKeypoints) throw Error("keypoint slot " + std::to_string(slot) + " does not exist (0..5)");
}

}  // namespace

bool Annotation::operator==(const Annotation& other) const {
  for (int i = 0; i < kNumKeypoints; ++i) {
    if (!Same(slots[i], other.slots[i])) return false;
  }
  return Same(palm, other.palm);
}

void KeypointEditor::Reset(const Annotation& annotation) {
  current_ = saved_ = annotation;
  ++version_;
  undo_.clear();
  redo_.clear();
}

void KeypointEditor::Apply(const Annotation& next) {
  if (next == current_) return;
  undo_.push_back(current_);
  redo_.clear();
  current_ = next;
  ++version_;
}

void KeypointEditor::Assign(int slot, const LinkPoint& point) {
  CheckSlot(slot);
  Annotation next = current_;
  next.slots[slot] = point;
  Apply(next);
}

void KeypointEditor::Clear(int slot) {
  CheckSlot(slot);
  Annotation next = current_;
  next.slots[slot].reset();
  Apply(next);
}

void KeypointEditor::Move(int from, int to) {
  CheckSlot(from);
  CheckSlot(to);
  Annotation next = current_;
  const auto moved = next.slots[from];
  if (from < to) {
    for (int i = from; i < to; ++i) next.slots[i] = next.slots[i + 1];
  } else {
    for (int i = from; i > to; --i) next.slots[i] = next.slots[i - 1];
  }
  next.slots[to] = moved;
  Apply(next);
}

void KeypointEditor::SetPalm(const LinkPoint& point) {
  Annotation next = current_;
  next.palm = point;
  Apply(next);
}

void KeypointEditor::ReplaceAll(const Annotation& annotation) { Apply(annotation); }

bool KeypointEditor::Undo() {
  if (undo_.empty()) return false;
  redo_.push_back(current_);
  current_ = undo_.back();
  undo_.pop_back();
  ++version_;
  return true;
}

bool KeypointEditor::Redo() {
  if (redo_.empty()) return false;
  undo_.push_back(current_);
  current_ = redo_.back();
  redo_.pop_back();
  ++version_;
  return true;
}

bool KeypointEditor::Complete() const {
  for (const auto& s : current_.slots) {
    if (!s) return false;
  }
  return true;
}

KeypointSet KeypointEditor::ToSet(const std::string& hand) const {
  std::string missing;
  KeypointSet set;
  set.hand = hand;
  for (int i = 0; i < kNumKeypoints; ++i) {
    if (current_.slots[i]) {
      set.keypoints.push_back(*current_.slots[i]);
    } else {
      missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    }
  }
  if (!missing.empty()) throw Error("keypoint slot(s) " + missing + " are empty; pick them before saving");
  set.palm_center = current_.palm;
  return set;
}

Annotation KeypointEditor::FromSet(const KeypointSet& set) {
  Annotation a;
  for (size_t i = 0; i < set.keypoints.size() && i < a.slots.size(); ++i) a.slots[i] = set.keypoints[i];
  a.palm = set.palm_center;
  return a;
}

}  // namespace geomatch::app
