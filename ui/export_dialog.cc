#include "ui/export_dialog.h"

#include <algorithm>
#include <cmath>

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QTreeWidget>
#include <QVBoxLayout>

#include "engine/core/file_util.h"
#include "engine/vehicle/vehicle_frame.h"
#include "ui/vehicle_link.h"

namespace perch::ui {
namespace {

bool Overridable(const std::string& check) { return check != "finite" && check != "time"; }

struct LimitKey {
  const char* key;
  const char* label;
  double VehicleOptions::*member;
  const char* unit;
};
const LimitKey kLimits[] = {
    {"max_horizontal_speed_mps", "Horizontal speed", &VehicleOptions::max_horizontal_speed_mps, "m/s"},
    {"max_vertical_speed_mps", "Vertical speed", &VehicleOptions::max_vertical_speed_mps, "m/s"},
    {"max_acceleration_mps2", "Acceleration", &VehicleOptions::max_acceleration_mps2, "m/s²"},
    {"max_jerk_mps3", "Jerk", &VehicleOptions::max_jerk_mps3, "m/s³"},
    {"max_yaw_rate_dps", "Yaw rate", &VehicleOptions::max_yaw_rate_dps, "°/s"},
};

QString OriginText(const std::optional<GeodeticOrigin>& o) {
  if (!o) return {};
  return QString("%1,%2,%3").arg(o->latitude_deg, 0, 'f', 7).arg(o->longitude_deg, 0, 'f', 7).arg(o->altitude_m, 0, 'f', 2);
}

}  // namespace

ExportDialog::ExportDialog(ExportSource source, QWidget* parent) : QDialog(parent), base_(std::move(source)) {
  setObjectName("exportDialog");
  setWindowTitle(tr("Export the landing plan"));
  link_ = new VehicleLink(this);
  Build();
  Review();
}

ExportDialog::~ExportDialog() { emit ViolationsChanged({}); }

void ExportDialog::Build() {
  auto* layout = new QVBoxLayout(this);
  auto* file = new QGroupBox(tr("File"), this);
  auto* form = new QFormLayout(file);
  format_ = new QComboBox(file);
  format_->setObjectName("exportFormat");
  const std::pair<const char*, QString> formats[] = {{"csv", tr("CSV setpoints")},
                                                     {"yaml", tr("YAML polynomial (mav_trajectory_generation)")},
                                                     {"plan", tr("QGroundControl mission (.plan)")},
                                                     {"wpl", tr("QGC WPL 110 waypoints")}};
  for (const auto& [key, label] : formats) format_->addItem(label, QString(key));
  frame_ = new QComboBox(file);
  frame_->setObjectName("exportFrame");
  frame_->addItem(tr("ENU (x east, y north, z up)"), "enu");
  frame_->addItem(tr("NED (PX4's local frame)"), "ned");
  frame_->setCurrentIndex(base_.options.export_options.frame == "ned" ? 1 : 0);
  altitude_ = new QComboBox(file);
  altitude_->addItem(tr("relative to home"), false);
  altitude_->addItem(tr("above mean sea level"), true);
  origin_ = new QLineEdit(OriginText(base_.geodetic_origin), file);
  origin_->setObjectName("exportOrigin");
  origin_->setPlaceholderText(tr("latitude, longitude, altitude (deg, deg, m)"));
  origin_->setToolTip(tr("The local frame's origin on the globe (the session's); the missions need one"));
  form->addRow(tr("Format"), format_);
  form->addRow(tr("Frame"), frame_);
  form->addRow(tr("Mission altitudes"), altitude_);
  form->addRow(tr("Origin"), origin_);
  auto* top = new QHBoxLayout;  // side by side: the checks get the height
  top->addWidget(file, 1);
  top->addWidget(BuildProfile());
  layout->addLayout(top);

  auto* checks = new QGroupBox(tr("Feasibility checks"), this);
  auto* checks_layout = new QVBoxLayout(checks);
  checks_ = new QTreeWidget(checks);
  checks_->setObjectName("exportChecks");
  checks_->setHeaderLabels({tr("Check"), tr("Result")});
  checks_->setRootIsDecorated(false);
  checks_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  checks_->setToolTip(tr("Tick a failed check to override it: the override is written into the file"));
  checks_->setMinimumHeight(checks_->fontMetrics().height() * 14);
  connect(checks_, &QTreeWidget::itemChanged, this, [this](QTreeWidgetItem* item) {
    if (filling_) return;
    SetOverride(item->text(0).toStdString(), item->checkState(0) == Qt::Checked);
  });
  verdict_ = new QLabel(checks);
  verdict_->setObjectName("exportVerdict");
  verdict_->setWordWrap(true);
  checks_layout->addWidget(checks_);
  checks_layout->addWidget(verdict_);
  layout->addWidget(checks, 1);
  layout->addWidget(BuildLink());

  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, this);
  export_ = buttons->addButton(tr("Export…"), QDialogButtonBox::AcceptRole);
  export_->setObjectName("exportButton");
  connect(export_, &QPushButton::clicked, this, &ExportDialog::ExportDialogSave);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  layout->addWidget(buttons);
  for (QComboBox* box : {format_, frame_, altitude_}) connect(box, &QComboBox::currentIndexChanged, this, &ExportDialog::Review);
  connect(origin_, &QLineEdit::editingFinished, this, &ExportDialog::Review);
  resize(960, 700);
}

QWidget* ExportDialog::BuildProfile() {
  auto* group = new QGroupBox(tr("Vehicle profile (its limits)"), this);
  auto* form = new QFormLayout(group);
  for (const LimitKey& l : kLimits) {
    auto* box = new QDoubleSpinBox(group);
    box->setObjectName(l.key);
    box->setRange(0.01, 1000);
    box->setDecimals(2);
    box->setSingleStep(0.1);
    box->setKeyboardTracking(false);
    box->setSuffix(QString(" %1").arg(QString::fromUtf8(l.unit)));
    box->setValue(base_.options.vehicle.*l.member);
    connect(box, &QDoubleSpinBox::valueChanged, this, &ExportDialog::Review);
    form->addRow(tr(l.label), box);
    limits_.emplace_back(l.key, box);
  }
  auto* reset = new QPushButton(tr("The run's vehicle"), group);
  reset->setToolTip(tr("Put back the limits the plan was made for"));
  connect(reset, &QPushButton::clicked, this, [this] {
    for (std::size_t i = 0; i < limits_.size(); ++i) limits_[i].second->setValue(base_.options.vehicle.*kLimits[i].member);
  });
  form->addRow(QString(), reset);
  return group;
}

QWidget* ExportDialog::BuildLink() {
  auto* group = new QGroupBox(tr("Vehicle link (MAVLink over UDP)"), this);
  auto* layout = new QVBoxLayout(group);
  auto* row = new QHBoxLayout;
  address_ = new QLineEdit("127.0.0.1:14540", group);
  address_->setObjectName("vehicleAddress");
  address_->setToolTip(tr("The vehicle's MAVLink address, HOST:PORT (PX4 SITL: 127.0.0.1:14540)"));
  send_ = new QPushButton(tr("Send to vehicle"), group);
  send_->setObjectName("sendToVehicle");
  send_->setToolTip(tr("Upload the landing as a mission (the MAVLink mission protocol)"));
  stream_ = new QPushButton(tr("Stream setpoints"), group);
  stream_->setObjectName("streamSetpoints");
  stream_->setToolTip(tr("Stream the landing as offboard position setpoints at export.setpoint_rate_hz"));
  stop_ = new QPushButton(tr("Stop"), group);
  stop_->setEnabled(false);
  row->addWidget(address_, 1);
  row->addWidget(send_);
  row->addWidget(stream_);
  row->addWidget(stop_);
  progress_ = new QProgressBar(group);
  progress_->setObjectName("linkProgress");
  progress_->setTextVisible(true);
  progress_->setValue(0);
  link_status_ = new QLabel(tr("Not connected"), group);
  link_status_->setObjectName("linkStatus");
  link_status_->setWordWrap(true);
  layout->addLayout(row);
  layout->addWidget(progress_);
  layout->addWidget(link_status_);
  connect(send_, &QPushButton::clicked, this, &ExportDialog::SendToVehicle);
  connect(stream_, &QPushButton::clicked, this, &ExportDialog::StreamSetpoints);
  connect(stop_, &QPushButton::clicked, link_, &VehicleLink::Cancel);
  connect(link_, &VehicleLink::UploadProgress, this, [this](int sent, int total, int retries) {
    progress_->setRange(0, total);
    progress_->setValue(sent);
    progress_->setFormat(tr("item %v of %m"));
    link_status_->setText(tr("Uploading: %1 of %2 items, %3 resends").arg(sent).arg(total).arg(retries));
  });
  connect(link_, &VehicleLink::StreamProgress, this, [this](int sent, int total, double rate_hz) {
    progress_->setRange(0, total);
    progress_->setValue(sent);
    progress_->setFormat(tr("setpoint %v of %m"));
    link_status_->setText(tr("Streaming: %1 of %2 setpoints at %3 Hz").arg(sent).arg(total).arg(rate_hz, 0, 'f', 1));
  });
  connect(link_, &VehicleLink::Finished, this, [this](bool ok, const QString& message) {
    link_status_->setText(ok ? message : tr("Failed: %1").arg(message));
    stop_->setEnabled(false);
    Review();  // the buttons as the checks allow
    emit LinkFinished(ok, message);
  });
  return group;
}

ExportRequest ExportDialog::Request() const {
  ExportRequest request;
  request.format = format_->currentData().toString().toStdString();
  request.overrides = overrides_;
  request.amsl = altitude_->currentData().toBool();
  GeodeticOrigin origin;
  const std::string text = origin_->text().trimmed().toStdString();
  if (!text.empty() && text != OriginText(base_.geodetic_origin).toStdString() && ParseGeodeticOrigin(text, &origin).ok()) {
    if (base_.geodetic_origin) origin.altitude_reference = base_.geodetic_origin->altitude_reference;
    request.origin = origin;
  }
  return request;
}

ExportSource ExportDialog::Source() const {
  ExportSource source = base_;
  for (std::size_t i = 0; i < limits_.size(); ++i) source.options.vehicle.*kLimits[i].member = limits_[i].second->value();
  source.options.export_options.frame = frame_->currentData().toString().toStdString();
  return source;
}

void ExportDialog::Review() {
  const ExportSource source = Source();
  const ExportRequest request = Request();
  StatusOr<ExportLimits> limits = LimitsFor(source, request);
  QString problem;
  GeodeticOrigin parsed;
  const std::string origin_text = origin_->text().trimmed().toStdString();
  if (!origin_text.empty() && !ParseGeodeticOrigin(origin_text, &parsed).ok()) {
    problem = tr("The origin is not latitude, longitude, altitude in degrees and metres.");
  }
  if (!limits.ok()) {
    problem = QString::fromStdString(limits.status().message());
    review_ = ExportReview{};
  } else {
    review_ = ReviewExport(source, *limits, overrides_);
  }
  const bool geodetic = FormatIsGeodetic(request.format);
  altitude_->setEnabled(geodetic);
  if (geodetic && !OriginFor(source, request)) problem = tr("A mission needs a geodetic origin: enter one.");
  ShowChecks();
  std::vector<Eigen::Vector3d> marks;
  for (const CheckResult& c : review_.checks) {
    if (c.passed) continue;
    for (double t : c.failed_at_s) marks.push_back(source.path.SampleAt(t).position.head<3>());
  }
  emit ViolationsChanged(marks);
  const bool allowed = problem.isEmpty() && limits.ok() && review_.ok();
  export_->setEnabled(allowed);
  const bool idle = !link_->busy();
  send_->setEnabled(allowed && idle && OriginFor(source, request).has_value());
  stream_->setEnabled(allowed && idle);
  if (!problem.isEmpty()) {
    verdict_->setText(problem);
  } else if (review_.ok()) {
    verdict_->setText(review_.overrides().empty()
                          ? tr("Every check passed on %1 samples every %2 ms.").arg(review_.samples).arg(review_.dt_s * 1e3)
                          : tr("Passed with overrides (written into the file): %1")
                                .arg(QString::fromStdString([&] {
                                  std::string joined;
                                  for (const std::string& o : review_.overrides()) joined += (joined.empty() ? "" : ", ") + o;
                                  return joined;
                                }())));
  } else {
    verdict_->setText(tr("Export is blocked until the failed checks pass or are overridden (tick them). The failures "
                         "are marked on the trajectory in red."));
  }
}

void ExportDialog::ShowChecks() {
  filling_ = true;
  checks_->clear();
  for (const CheckResult& c : review_.checks) {
    auto* item = new QTreeWidgetItem(checks_);
    item->setText(0, QString::fromStdString(c.name));
    const QString result =
        c.passed ? tr("passed") : QString::fromStdString(c.failure) + (c.failures > 1 ? tr(" (and %1 more)").arg(c.failures - 1) : "");
    item->setText(1, result);
    item->setToolTip(1, result);
    if (!c.passed) {
      item->setForeground(0, c.overridden ? QColor(230, 150, 30) : QColor(220, 50, 40));
      item->setForeground(1, c.overridden ? QColor(230, 150, 30) : QColor(220, 50, 40));
      if (Overridable(c.name)) {
        item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
        item->setCheckState(0, c.overridden ? Qt::Checked : Qt::Unchecked);
      }
    }
  }
  filling_ = false;
}

bool ExportDialog::export_allowed() const { return export_->isEnabled(); }

void ExportDialog::SetOverride(const std::string& check, bool override) {
  if (!Overridable(check)) return;
  overrides_.erase(std::remove(overrides_.begin(), overrides_.end(), check), overrides_.end());
  if (override) overrides_.push_back(check);
  Review();
}

QDoubleSpinBox* ExportDialog::LimitEditor(const std::string& key) const {
  for (const auto& [k, box] : limits_) {
    if (k == key) return box;
  }
  return nullptr;
}

bool ExportDialog::ExportTo(const QString& path, QString* error) {
  StatusOr<PreparedExport> prepared = PrepareExport(Source(), Request());
  Status s = prepared.ok() ? WriteFileAtomically(path.toStdString(), prepared->text) : prepared.status();
  if (!s.ok()) {
    if (error) *error = QString::fromStdString(s.message());
    return false;
  }
  link_status_->setText(tr("Exported to %1").arg(path));
  return true;
}

void ExportDialog::ExportDialogSave() {
  const QString format = format_->currentData().toString();
  const QString path = QFileDialog::getSaveFileName(this, tr("Export the landing plan"), "landing." + format);
  if (path.isEmpty()) return;
  QString error;
  if (!ExportTo(path, &error)) link_status_->setText(tr("Not exported: %1").arg(error));
}

void ExportDialog::OnLinkStarted() {
  link_status_->setText(tr("Waiting for the vehicle's heartbeat at %1…").arg(address_->text()));
  send_->setEnabled(false);
  stream_->setEnabled(false);
  stop_->setEnabled(true);
}

void ExportDialog::SendToVehicle() {
  ExportRequest request = Request();
  request.format = "mission";
  StatusOr<PreparedExport> prepared = PrepareExport(Source(), request);
  QString error;
  if (!prepared.ok()) {
    link_status_->setText(tr("Not sent: %1").arg(QString::fromStdString(prepared.status().message())));
    return;
  }
  if (!link_->Upload(address_->text().trimmed(), *prepared->mission, mavlink::UploadOptions{}, &error)) {
    link_status_->setText(error);
    return;
  }
  OnLinkStarted();
}

void ExportDialog::StreamSetpoints() {
  ExportRequest request = Request();
  request.format = "stream";
  const ExportSource source = Source();
  StatusOr<PreparedExport> prepared = PrepareExport(source, request);
  QString error;
  if (!prepared.ok()) {
    link_status_->setText(tr("Not streamed: %1").arg(QString::fromStdString(prepared.status().message())));
    return;
  }
  if (!link_->Stream(address_->text().trimmed(), source.path, source.options.export_options,
                     source.options.export_options.setpoint_rate_hz, 5000, &error)) {
    link_status_->setText(error);
    return;
  }
  OnLinkStarted();
}

}  // namespace perch::ui
