#include "ui/site_dock.h"

#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QVBoxLayout>

namespace perch::ui {

SiteDock::SiteDock(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  const char* axes[3] = {"x (east)", "y (north)", "z (up)"};
  for (int k = 0; k < 3; ++k) {
    box_[k] = new QDoubleSpinBox(this);
    box_[k]->setObjectName(QString("interest%1").arg("xyz"[k]));
    box_[k]->setRange(-10000, 10000);
    box_[k]->setDecimals(2);
    box_[k]->setSuffix(" m");
    form->addRow(tr(axes[k]), box_[k]);
  }
  layout->addWidget(new QLabel(tr("<b>Interest point</b> — click the scene, or type:"), this));
  layout->addLayout(form);
  auto* set = new QPushButton(tr("Set interest point"), this);
  set->setObjectName("setInterest");
  connect(set, &QPushButton::clicked, this, [this] {
    emit InterestPointEntered(Eigen::Vector3d(box_[0]->value(), box_[1]->value(), box_[2]->value()));
  });
  layout->addWidget(set);
  site_label_ = new QLabel(this);
  site_label_->setObjectName("siteLabel");
  site_label_->setWordWrap(true);
  site_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(site_label_);
  layout->addStretch(1);
}

void SiteDock::Show(const std::optional<Eigen::Vector3d>& interest, const std::optional<LandingSite>& site,
                    bool has_field, std::size_t candidates) {
  if (interest) {
    for (int k = 0; k < 3; ++k) {
      const QSignalBlocker block(box_[k]);
      box_[k]->setValue((*interest)[k]);
    }
  }
  if (!site) {
    site_label_->setText(has_field ? tr("No candidate site in the field yet.") : tr("No confidence field yet."));
    return;
  }
  const Eigen::Vector3d& p = site->cell.position_m;
  const QString distance = interest ? tr("%1 m from the interest point").arg(site->distance_to_interest_m, 0, 'f', 2)
                                    : tr("no interest point: the most confident candidate");
  site_label_->setText(tr("<b>Site</b> (%1, %2, %3) m<br>confidence %4, support %5<br>%6<br>%7 candidates")
                           .arg(p.x(), 0, 'f', 2).arg(p.y(), 0, 'f', 2).arg(p.z(), 0, 'f', 2)
                           .arg(site->cell.confidence, 0, 'f', 2).arg(site->cell.support, 0, 'f', 0)
                           .arg(distance)
                           .arg(candidates));
}

}  // namespace perch::ui
