// File > New Simulated Session and File > Import: the questions that describe a session to
// make, as a SessionJob for the worker (ui/pipeline_worker.h). Nothing runs here.
#pragma once

#include <optional>

#include "ui/pipeline_worker.h"

class QWidget;

namespace perch::ui {

// The scenario (from the scenario folders), the altitude, the seed and the folder; nothing when
// the analyst cancels a question.
std::optional<SessionJob> AskForSimulatedSession(QWidget* parent);
// The format (EuRoC/ASL or geotagged photos), the source folder and the folder to write.
std::optional<SessionJob> AskForImport(QWidget* parent);

}  // namespace perch::ui
