// Flight > Fly…: the closed loop to fly — a scenario with a closed_loop block, the objective,
// the seed, the perception (emulated, as the paper's Sect. IV, or vision: the whole pipeline on
// rendered images) and the folder the flight is recorded into as a session.
#pragma once

#include <optional>

#include <QString>

#include "ui/pipeline_worker.h"

class QWidget;

namespace perch::ui {

// The scenarios perch fly can fly (those with a closed_loop block), by name.
QStringList FlyableScenarios();

// Asks; nothing when cancelled. `parent_dir`: where the recorded session goes by default.
std::optional<FlightJob> AskForFlight(QWidget* parent, const QString& parent_dir);

}  // namespace perch::ui
