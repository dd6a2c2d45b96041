#include "ui/session_dialogs.h"

#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QMessageBox>
#include <QStringList>

#include "engine/sim/simulator.h"

namespace perch::ui {

std::optional<SessionJob> AskForSimulatedSession(QWidget* parent) {
  const QString title = QObject::tr("New simulated session");
  QStringList scenarios;
  for (const std::string& name : sim::ListScenarios(sim::DefaultScenarioDirs())) scenarios << QString::fromStdString(name);
  if (scenarios.isEmpty()) {
    QMessageBox::warning(parent, title, QObject::tr("No scenario files found (set PERCH_SCENARIO_DIR)."));
    return std::nullopt;
  }
  bool ok = false;
  const int building = std::max(0, static_cast<int>(scenarios.indexOf("building")));
  const QString scenario = QInputDialog::getItem(parent, title, QObject::tr("Scenario:"), scenarios, building, false, &ok);
  if (!ok) return std::nullopt;
  const double altitude =
      QInputDialog::getDouble(parent, title, QObject::tr("Altitude (m, 0: the scenario's):"), 0, 0, 100, 2, &ok);
  if (!ok) return std::nullopt;
  const int seed = QInputDialog::getInt(parent, title, QObject::tr("Seed:"), 1, 0, 1 << 30, 1, &ok);
  if (!ok) return std::nullopt;
  const QString out = QFileDialog::getExistingDirectory(parent, QObject::tr("Folder for the new session"));
  if (out.isEmpty()) return std::nullopt;
  SessionJob job;
  job.kind = SessionJob::Kind::kSimulate;
  job.scenario = scenario.toStdString();
  job.simulate.altitude_m = altitude;
  job.simulate.seed = seed;
  job.out = (out + "/" + scenario + (altitude > 0 ? QString("-%1").arg(altitude) : QString())).toStdString();
  return job;
}

std::optional<SessionJob> AskForImport(QWidget* parent) {
  bool ok = false;
  const QString format = QInputDialog::getItem(parent, QObject::tr("Import a flight"), QObject::tr("Format:"),
                                               {"euroc", "images"}, 0, false, &ok);
  if (!ok) return std::nullopt;
  const QString source = QFileDialog::getExistingDirectory(
      parent, format == "euroc" ? QObject::tr("The EuRoC mav0 folder") : QObject::tr("The folder of photos"));
  if (source.isEmpty()) return std::nullopt;
  const QString out = QFileDialog::getExistingDirectory(parent, QObject::tr("Folder for the new session"));
  if (out.isEmpty()) return std::nullopt;
  SessionJob job;
  job.kind = format == "euroc" ? SessionJob::Kind::kImportEuroc : SessionJob::Kind::kImportImages;
  job.source = source.toStdString();
  job.out = (out + "/" + QFileInfo(source).fileName() + "-session").toStdString();
  return job;
}

}  // namespace perch::ui
