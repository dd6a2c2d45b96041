// The image dock's view: one camera frame with its landing map over it in the paper's colours
// (or the confidence, or the raw disparity), the map's best point marked; zoomed with the wheel
// around the cursor and panned by dragging; hovering reads out the pixel under the cursor (label,
// confidence, height above the ground, disparity and why it was refused). Shows a hint while
// there is no image.
#pragma once

#include <memory>

#include <QGraphicsView>
#include <QImage>
#include <opencv2/core.hpp>

#include "ui/frame_record.h"

class QGraphicsPixmapItem;
class QGraphicsPathItem;
class QGraphicsSimpleTextItem;

namespace perch::ui {

class ImageView : public QGraphicsView {
  Q_OBJECT

 public:
  explicit ImageView(QWidget* parent = nullptr);

  enum class Overlay { kNone, kLanding, kConfidence, kDisparity };

  void SetImage(const QImage& image);
  // `grey`: CV_8UC1, the view the maps were computed in; `record` null: the image alone (a frame
  // without a stereo pair, or not processed yet).
  void ShowFrame(const cv::Mat& grey, std::shared_ptr<const FrameRecord> record);
  void SetOverlay(Overlay overlay);
  Overlay overlay() const { return overlay_; }
  // What the legend shows for the current overlay (rich text).
  QString LegendHtml() const;
  // The inspector's text for an image pixel; empty outside the maps.
  QString InspectPixel(int u, int v) const;
  const FrameRecord* record() const { return record_.get(); }
  // What the view shows now (the image with its overlay), for tests and snapshots.
  QImage displayed_image() const;
  void Clear();
  bool has_image() const { return has_image_; }
  // Scales the image to fit the view, keeping its aspect ratio.
  void FitToView();
  // Current magnification: 1.0 shows one image pixel per screen pixel.
  double zoom() const;

 protected:
  void wheelEvent(QWheelEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;

 signals:
  void PixelInspected(const QString& text);

 private:
  void Render();

  QGraphicsPixmapItem* pixmap_ = nullptr;
  QGraphicsPathItem* best_marker_ = nullptr;
  cv::Mat grey_;
  std::shared_ptr<const FrameRecord> record_;
  Overlay overlay_ = Overlay::kLanding;
  QGraphicsSimpleTextItem* hint_ = nullptr;
  bool has_image_ = false;
  bool fitted_ = true;  // keep fitting on resize until the analyst zooms by hand
};

}  // namespace perch::ui
