#include "app/inspector/grasp_table.h"

#include <algorithm>
#include <set>

namespace geomatch::app {
namespace {

// A column's value as a key that compares: numbers and texts, with "missing" kept apart.
struct Key {
  bool missing = false;
  double number = 0;
  const std::string* text = nullptr;
};

Key KeyOf(const GraspRow& r, GraspColumn c) {
  auto optional = [](const auto& v) { return v ? Key{false, static_cast<double>(*v), nullptr} : Key{true}; };
  switch (c) {
    case GraspColumn::kIndex: return {false, static_cast<double>(r.index)};
    case GraspColumn::kHand: return {false, 0, &r.hand};
    case GraspColumn::kObject: return {false, 0, &r.object};
    case GraspColumn::kMethod: return {false, 0, &r.method};
    case GraspColumn::kHeld: return optional(r.held);
    case GraspColumn::kProbability: return optional(r.probability);
    case GraspColumn::kSettle: return optional(r.settle);
    case GraspColumn::kCause: return r.held ? Key{false, 0, &r.cause} : Key{true};
    case GraspColumn::kEpsilon: return optional(r.epsilon);
  }
  return {true};
}

}  // namespace

const char* GraspColumnName(GraspColumn column) {
  static const char* const kNames[kGraspColumns] = {"#", "hand", "object", "method", "held", "p", "settle mm",
                                                    "cause", "epsilon"};
  return kNames[static_cast<int>(column)];
}

void GraspTable::SetRows(std::vector<GraspRow> rows) {
  rows_ = std::move(rows);
  filter_ = {};
  Update();
}

void GraspTable::SortBy(GraspColumn column, bool ascending) {
  sort_column_ = column;
  ascending_ = ascending;
  Update();
}

void GraspTable::SetFilter(GraspFilter filter) {
  filter_ = std::move(filter);
  Update();
}

void GraspTable::Update() {
  visible_.clear();
  auto pass = [](const std::string& want, const std::string& value) { return want.empty() || want == value; };
  for (int i = 0; i < static_cast<int>(rows_.size()); ++i) {
    const GraspRow& r = rows_[i];
    if (filter_.failures_only && !(r.held && !*r.held)) continue;
    if (!pass(filter_.hand, r.hand) || !pass(filter_.method, r.method) || !pass(filter_.object, r.object)) continue;
    visible_.push_back(i);
  }
  // Stable, with the grasp's index as the last word, so equal keys keep the file's order.
  std::stable_sort(visible_.begin(), visible_.end(), [&](int a, int b) {
    const Key ka = KeyOf(rows_[a], sort_column_), kb = KeyOf(rows_[b], sort_column_);
    if (ka.missing != kb.missing) return kb.missing;
    if (ka.missing) return false;
    const int order = ka.text ? ka.text->compare(*kb.text) : (ka.number < kb.number ? -1 : ka.number > kb.number);
    return ascending_ ? order < 0 : order > 0;
  });
}

int GraspTable::Step(int row, int delta) const {
  if (visible_.empty()) return -1;
  const auto it = std::find(visible_.begin(), visible_.end(), row);
  if (it == visible_.end()) return delta >= 0 ? visible_.front() : visible_.back();
  const long at = std::clamp<long>(std::distance(visible_.begin(), it) + delta, 0, static_cast<long>(visible_.size()) - 1);
  return visible_[at];
}

std::vector<std::string> GraspTable::Values(GraspColumn column) const {
  std::set<std::string> values;
  for (const GraspRow& r : rows_) {
    if (column == GraspColumn::kHand) values.insert(r.hand);
    if (column == GraspColumn::kObject) values.insert(r.object);
    if (column == GraspColumn::kMethod) values.insert(r.method);
    if (column == GraspColumn::kCause && r.held && !*r.held) values.insert(r.cause);
  }
  return {values.begin(), values.end()};
}

}  // namespace geomatch::app
