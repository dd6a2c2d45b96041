#include "ui/image_dock.h"

#include <utility>

#include <QButtonGroup>
#include <QHBoxLayout>
#include <QLabel>
#include <QRadioButton>
#include <QVBoxLayout>

#include "ui/image_view.h"

namespace perch::ui {

ImageDock::ImageDock(QWidget* parent) : QWidget(parent) {
  view_ = new ImageView(this);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* overlay_row = new QHBoxLayout;
  auto* overlays = new QButtonGroup(this);
  const std::pair<ImageView::Overlay, QString> modes[] = {{ImageView::Overlay::kLanding, tr("Landing map")},
                                                          {ImageView::Overlay::kConfidence, tr("Confidence")},
                                                          {ImageView::Overlay::kDisparity, tr("Disparity")},
                                                          {ImageView::Overlay::kNone, tr("Image")}};
  for (const auto& [mode, name] : modes) {
    auto* button = new QRadioButton(name, this);
    button->setObjectName(QString("overlay%1").arg(static_cast<int>(mode)));
    button->setChecked(mode == ImageView::Overlay::kLanding);
    overlays->addButton(button, static_cast<int>(mode));
    overlay_row->addWidget(button);
  }
  overlay_row->addStretch(1);
  layout->addLayout(overlay_row);
  legend_ = new QLabel(view_->LegendHtml(), this);
  legend_->setObjectName("legend");
  layout->addWidget(legend_);
  layout->addWidget(view_, 1);
  inspector_ = new QLabel(tr("Hover over the image to inspect a pixel"), this);
  inspector_->setObjectName("inspector");
  inspector_->setWordWrap(true);
  inspector_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(inspector_);
  connect(overlays, &QButtonGroup::idClicked, this, [this](int id) {
    view_->SetOverlay(static_cast<ImageView::Overlay>(id));
    legend_->setText(view_->LegendHtml());
  });
  connect(view_, &ImageView::PixelInspected, inspector_, &QLabel::setText);
}

// Frames are numbered from 0, as the session's images and the reports number them.
void ImageDock::DescribeFrame(int index, const FrameRecord* record, bool earlier_options) {
  const QString earlier = record && earlier_options ? tr(" (processed with earlier parameters)") : QString();
  if (!record) {
    inspector_->setText(tr("Frame %1 is not processed yet").arg(index));
  } else if (!record->has_pair) {
    inspector_->setText(tr("Frame %1%2: no stereo pair: %3").arg(index).arg(earlier, QString::fromStdString(record->reject_reason)));
  } else {
    inspector_->setText(tr("Frame %1%2, paired with frame %3; %4 — hover to inspect a pixel")
                            .arg(index)
                            .arg(earlier)
                            .arg(record->reference)
                            .arg(record->has_best ? tr("best confidence %1").arg(record->best_confidence, 0, 'f', 2)
                                                  : tr("no safe pixel")));
  }
}

void ImageDock::DescribeFlightFrame(int index, double t_s) {
  inspector_->setText(tr("Frame %1 of the flight, t = %2 s: the camera's view (replay the flown session for its "
                         "landing maps)").arg(index).arg(t_s, 0, 'f', 2));
}

}  // namespace perch::ui
