// The export dialog (File > Export Plan…): the plan shown, checked and sent to the vehicle. The
// format (CSV setpoints, mav_trajectory_generation YAML, QGroundControl .plan, QGC WPL), the
// frame (ENU or NED), the mission's altitude reference, the geodetic origin and the vehicle
// profile (its limits) are chosen here; the feasibility checks (engine/vehicle/export_checks)
// run again on every change and are listed, each failure marked on the trajectory in the 3D view
// (ViolationsChanged). Export stays disabled until every check passes or the failing ones are
// overridden, and an override is written into the file. Send to vehicle uploads the mission
// over MAVLink (UDP) with its progress and resends; Stream setpoints streams them with the live
// rate.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <QDialog>

#include <Eigen/Core>

#include "engine/vehicle/export_checks.h"
#include "engine/vehicle/exporter.h"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QTreeWidget;

namespace perch::ui {

class VehicleLink;

class ExportDialog : public QDialog {
  Q_OBJECT

 public:
  // `source`: the plan shown with its run's options, start and field (ExportSourceOfPlan).
  explicit ExportDialog(ExportSource source, QWidget* parent = nullptr);
  ~ExportDialog() override;

  const ExportReview& review() const { return review_; }
  bool export_allowed() const;
  // The request and the source as the controls make them now.
  ExportRequest Request() const;
  ExportSource Source() const;
  // Writes the export (atomically) to `path`; false, with `error`, when the checks refuse it or
  // it cannot be written.
  bool ExportTo(const QString& path, QString* error);
  // Lets a failing check through (or not); finite and time are never.
  void SetOverride(const std::string& check, bool override);
  // The vehicle profile's editor of a limit by its key in the vehicle section
  // ("max_horizontal_speed_mps"), the format and frame choosers, for tests.
  QDoubleSpinBox* LimitEditor(const std::string& key) const;
  QComboBox* format_box() const { return format_; }
  QLineEdit* address_edit() const { return address_; }
  VehicleLink* link() const { return link_; }

 public slots:
  void Review();  // the checks again, with the controls as they are
  void SendToVehicle();
  void StreamSetpoints();

 signals:
  // The positions where a check failed (world, m), to mark on the trajectory; empty: none.
  void ViolationsChanged(const std::vector<Eigen::Vector3d>& points);
  void LinkFinished(bool ok, const QString& message);

 private:
  void Build();
  QWidget* BuildProfile();
  QWidget* BuildLink();
  void ShowChecks();
  void ExportDialogSave();
  void OnLinkStarted();  // an upload or stream under way: the buttons and the status say so

  ExportSource base_;
  ExportReview review_;
  std::vector<std::string> overrides_;
  QComboBox *format_ = nullptr, *frame_ = nullptr, *altitude_ = nullptr;
  QLineEdit* origin_ = nullptr;
  std::vector<std::pair<std::string, QDoubleSpinBox*>> limits_;
  QTreeWidget* checks_ = nullptr;
  QLabel* verdict_ = nullptr;
  QPushButton* export_ = nullptr;
  QLineEdit* address_ = nullptr;
  QPushButton *send_ = nullptr, *stream_ = nullptr, *stop_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* link_status_ = nullptr;
  VehicleLink* link_ = nullptr;
  bool filling_ = false;  // the check list is being filled: its item changes are not overrides
};

}  // namespace perch::ui
