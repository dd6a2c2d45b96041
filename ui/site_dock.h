// The landing-site dock: the interest point (typed, or placed by a click in the 3D view) and the
// site the engine's rule (SelectSite) chooses for it on the latest field.
#pragma once

#include <optional>

#include <QWidget>

#include <Eigen/Core>

#include "engine/field/site_selector.h"

class QDoubleSpinBox;
class QLabel;

namespace perch::ui {

class SiteDock : public QWidget {
  Q_OBJECT

 public:
  explicit SiteDock(QWidget* parent = nullptr);
  // What the dock shows: the interest point in the boxes, the site (or why there is none).
  void Show(const std::optional<Eigen::Vector3d>& interest_point_m, const std::optional<LandingSite>& site,
            bool has_field, std::size_t candidates);

 signals:
  // "Set interest point" with the typed coordinates.
  void InterestPointEntered(const Eigen::Vector3d& point_m);

 private:
  QDoubleSpinBox* box_[3] = {nullptr, nullptr, nullptr};
  QLabel* site_label_ = nullptr;
};

}  // namespace perch::ui
