// The image dock's panel: the overlay switch (landing map, confidence, disparity, image), the
// legend, the ImageView with the frame, and the pixel inspector below it, which says what the
// frame holds until the cursor asks about a pixel.
#pragma once

#include <memory>

#include <QWidget>

#include "ui/frame_record.h"

class QLabel;

namespace perch::ui {

class ImageView;

class ImageDock : public QWidget {
  Q_OBJECT

 public:
  explicit ImageDock(QWidget* parent = nullptr);
  ImageView* view() const { return view_; }
  // The inspector's line for frame `index` (its record null when not processed yet);
  // `earlier_options`: processed before the options now applied.
  void DescribeFrame(int index, const FrameRecord* record, bool earlier_options);
  // The inspector's line for frame `index` of a flight (flown now, or the session one recorded):
  // its time; its landing maps are a replay's to make.
  void DescribeFlightFrame(int index, double t_s);

 private:
  ImageView* view_ = nullptr;
  QLabel* legend_ = nullptr;
  QLabel* inspector_ = nullptr;
};

}  // namespace perch::ui
