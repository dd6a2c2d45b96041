// The image dock: one camera frame (later with the landing map over it), zoomed with the wheel
// around the cursor and panned by dragging. Shows a hint while there is no image.
#pragma once

#include <QGraphicsView>
#include <QImage>

class QGraphicsPixmapItem;
class QGraphicsSimpleTextItem;

namespace perch::ui {

class ImageView : public QGraphicsView {
  Q_OBJECT

 public:
  explicit ImageView(QWidget* parent = nullptr);

  void SetImage(const QImage& image);
  void Clear();
  bool has_image() const { return has_image_; }
  // Scales the image to fit the view, keeping its aspect ratio.
  void FitToView();
  // Current magnification: 1.0 shows one image pixel per screen pixel.
  double zoom() const;

 protected:
  void wheelEvent(QWheelEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

 private:
  QGraphicsPixmapItem* pixmap_ = nullptr;
  QGraphicsSimpleTextItem* hint_ = nullptr;
  bool has_image_ = false;
  bool fitted_ = true;  // keep fitting on resize until the analyst zooms by hand
};

}  // namespace perch::ui
