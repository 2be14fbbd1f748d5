#pragma once
// The inspector's table of grasps (a grasps file with its eval report, or a data set's kept
// grasps): one row per grasp, sorted by any column and filtered by outcome, hand, method and
// object. Plain data, no GUI: the panel draws what VisibleRows() lists, tests drive the rest.
#include <optional>
#include <string>
#include <vector>

namespace geomatch::app {

struct GraspRow {
  int index = 0;  // the grasp's position in its file (or in the data set's kept grasps)
  std::string hand, object, method;
  // What the eval report says of the grasp; empty without a report.
  std::optional<bool> held;
  std::optional<double> probability;  // trials held / trials run, when the report has trials
  std::optional<double> settle;       // m the object moved while settling
  std::string cause;                  // "penetration", "push", ... ("" when held or unknown)
  std::optional<double> epsilon;      // Ferrari-Canny quality
};

enum class GraspColumn { kIndex, kHand, kObject, kMethod, kHeld, kProbability, kSettle, kCause, kEpsilon };
inline constexpr int kGraspColumns = 9;
const char* GraspColumnName(GraspColumn column);

// Which rows show: an empty string lets every value through.
struct GraspFilter {
  bool failures_only = false;  // rows the report says did not hold
  std::string hand, method, object;
  bool operator==(const GraspFilter&) const = default;
};

class GraspTable {
 public:
  void SetRows(std::vector<GraspRow> rows);
  const std::vector<GraspRow>& rows() const { return rows_; }
  // Rows without a value in the column (no report) sort after those with one, either way.
  void SortBy(GraspColumn column, bool ascending);
  GraspColumn sort_column() const { return sort_column_; }
  bool sort_ascending() const { return ascending_; }
  void SetFilter(GraspFilter filter);
  const GraspFilter& filter() const { return filter_; }
  // Positions in rows(), in display order: sorted, filtered.
  const std::vector<int>& VisibleRows() const { return visible_; }
  // The visible row `delta` places after `row` in display order, clamped to the ends; the first
  // (delta > 0) or last visible row when `row` is not visible; -1 when none is.
  int Step(int row, int delta) const;
  // The distinct values of a column, sorted, for the filter menus.
  std::vector<std::string> Values(GraspColumn column) const;

 private:
  void Update();
  std::vector<GraspRow> rows_;
  std::vector<int> visible_;
  GraspColumn sort_column_ = GraspColumn::kIndex;
  bool ascending_ = true;
  GraspFilter filter_;
};

}  // namespace geomatch::app
