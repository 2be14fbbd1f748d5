#pragma once
// geomatch render --sheet: many grasps of a grasps file on one PNG, with their report's verdicts.
#include <string>

#include "core/data/catalog.h"

namespace geomatch::app {

struct SheetRequest {
  std::string grasps, report, out, backend = "osmesa";
  int count = 16, columns = 4;
  bool failures = false;  // only the grasps the report says failed
};

// Throws geomatch::Error naming the file: a report of another batch of grasps (or a shard of
// one), --failures without a report, nothing left to draw, an output that cannot be written.
void RenderSheet(const SheetRequest& request, const DataRoot& data);

}  // namespace geomatch::app
