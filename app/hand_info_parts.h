#pragma once
// hand-info's collision matrix (text and JSON) and its --sweep picture, apart from the rest of
// the command so each stays small.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/hand/hand_checks.h"
#include "core/synth/collision_matrix.h"

namespace geomatch::app {

// Adds --collisions FILE (an SRDF, or its <disable_collisions> elements; docs/FORMATS.md) to a
// command that loads a hand for synthesis; returns the storage.
std::string* AddCollisionsOption(CLI::App* command);

nlohmann::json CollisionMatrixJson(const HandModel& hand, const CollisionMatrix& matrix);
// The disabled pairs grouped by reason, the checked ones counted, the samples and the hash.
void PrintCollisionMatrix(const HandModel& hand, const CollisionMatrix& matrix);

// The sweep picture (app/hand_sweep.h) with the aperture, the checked pairs that overlap and the
// linkages torn open at each pose; written atomically to `png`.
void WriteSweep(const HandModel& hand, const HandCheck& check, const CollisionMatrix& matrix,
                const std::filesystem::path& png);

}  // namespace geomatch::app
