#include "ui/flight_dialog.h"

#include <filesystem>

#include <QCheckBox>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>

#include "engine/planning/planning_options.h"
#include "engine/sim/simulator.h"

namespace perch::ui {

QStringList FlyableScenarios() {
  QStringList names;
  for (const std::string& name : sim::ListScenarios(sim::DefaultScenarioDirs())) {
    std::string path;
    sim::Scenario scenario;
    if (sim::FindScenarioFile(name, sim::DefaultScenarioDirs(), &path).ok() && sim::LoadScenario(path, &scenario).ok() &&
        scenario.closed_loop) {
      names << QString::fromStdString(name);
    }
  }
  return names;
}

std::optional<FlightJob> AskForFlight(QWidget* parent, const QString& parent_dir) {
  QDialog dialog(parent);
  dialog.setObjectName("flightDialog");
  dialog.setWindowTitle(QObject::tr("Fly the closed loop"));
  auto* form = new QFormLayout(&dialog);
  auto* scenario = new QComboBox(&dialog);
  scenario->addItems(FlyableScenarios());
  scenario->setToolTip(QObject::tr("Scenarios with a closed_loop block (its start, landing time and time limit)"));
  auto* objective = new QComboBox(&dialog);
  for (const std::string& name : ObjectiveNames()) objective->addItem(QString::fromStdString(name));
  objective->setCurrentText("J1-2-3");
  auto* seed = new QSpinBox(&dialog);
  seed->setRange(0, 1 << 30);
  seed->setValue(1);
  auto* perception = new QComboBox(&dialog);
  perception->addItems({"emulated", "vision"});
  perception->setToolTip(QObject::tr("emulated: confidences synthesised from the scene, as the paper's Sect. IV\n"
                                     "vision: the whole pipeline on the rendered images (slower)"));
  auto* out = new QLineEdit(&dialog);
  auto* browse = new QPushButton(QObject::tr("Browse…"), &dialog);
  auto* overwrite = new QCheckBox(QObject::tr("Replace it if it exists"), &dialog);
  const auto suggest = [&] {
    out->setText(QDir(parent_dir).filePath(QString("%1-%2-seed%3").arg(scenario->currentText(), objective->currentText())
                                               .arg(seed->value())));
  };
  suggest();
  QObject::connect(scenario, &QComboBox::currentTextChanged, &dialog, suggest);
  QObject::connect(objective, &QComboBox::currentTextChanged, &dialog, suggest);
  QObject::connect(seed, &QSpinBox::valueChanged, &dialog, suggest);
  QObject::connect(browse, &QPushButton::clicked, &dialog, [&] {
    const QString dir = QFileDialog::getExistingDirectory(&dialog, QObject::tr("Folder for the flown session"), parent_dir);
    if (!dir.isEmpty()) out->setText(QDir(dir).filePath(QFileInfo(out->text()).fileName()));
  });
  auto* out_row = new QHBoxLayout;
  out_row->addWidget(out, 1);
  out_row->addWidget(browse);
  form->addRow(QObject::tr("Scenario"), scenario);
  form->addRow(QObject::tr("Objective"), objective);
  form->addRow(QObject::tr("Seed"), seed);
  form->addRow(QObject::tr("Perception"), perception);
  form->addRow(QObject::tr("Session folder"), out_row);
  form->addRow(QString(), overwrite);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
  buttons->button(QDialogButtonBox::Ok)->setText(QObject::tr("Fly"));
  buttons->button(QDialogButtonBox::Ok)->setEnabled(scenario->count() > 0);
  form->addRow(buttons);
  if (scenario->count() == 0) form->addRow(new QLabel(QObject::tr("No scenario has a closed_loop block."), &dialog));
  QObject::connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
  QObject::connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  if (dialog.exec() != QDialog::Accepted) return std::nullopt;
  FlightJob job;
  job.scenario = scenario->currentText().toStdString();
  job.objective = objective->currentText().toStdString();
  job.seed = seed->value();
  job.perception = perception->currentText().toStdString();
  job.out = out->text().toStdString();
  job.overwrite = overwrite->isChecked();
  return job;
}

}  // namespace perch::ui
