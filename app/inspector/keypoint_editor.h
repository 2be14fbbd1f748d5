#pragma once
// The keypoint annotation being edited: six slots and a palm centre, with undo/redo of every
// edit and a record of what was last saved. No GUI here, so tests drive it directly.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/hand/keypoints.h"

namespace geomatch::app {

struct Annotation {
  std::array<std::optional<LinkPoint>, kNumKeypoints> slots;
  std::optional<LinkPoint> palm;
  bool operator==(const Annotation& other) const;
};

class KeypointEditor {
 public:
  // Starts over from `annotation` (no history; it counts as saved).
  void Reset(const Annotation& annotation = {});
  const Annotation& annotation() const { return current_; }

  void Assign(int slot, const LinkPoint& point);
  void Clear(int slot);
  // Moves slot `from` to position `to`, shifting the slots between (reordering).
  void Move(int from, int to);
  void SetPalm(const LinkPoint& point);
  void ReplaceAll(const Annotation& annotation);  // e.g. a suggestion; undoable

  bool Undo();
  bool Redo();
  bool CanUndo() const { return !undo_.empty(); }
  bool CanRedo() const { return !redo_.empty(); }

  // Changes whenever the annotation does (edits, undo, redo, reset): a cheap "redraw?" test.
  uint64_t version() const { return version_; }
  bool Dirty() const { return !(current_ == saved_); }
  void MarkSaved() { saved_ = current_; }
  bool Complete() const;
  // Throws geomatch::Error naming the empty slots if the annotation is incomplete.
  KeypointSet ToSet(const std::string& hand) const;
  static Annotation FromSet(const KeypointSet& set);

 private:
  void Apply(const Annotation& next);
  Annotation current_, saved_;
  std::vector<Annotation> undo_, redo_;
  uint64_t version_ = 0;
};

}  // namespace geomatch::app
