#include "ui/image_view.h"

#include <algorithm>
#include <cmath>

#include <QGraphicsPixmapItem>
#include <QGraphicsScene>
#include <QGraphicsSimpleTextItem>
#include <QWheelEvent>

namespace perch::ui {
namespace {
constexpr double kZoomStep = 1.25;  // per wheel notch
constexpr double kMinZoom = 0.02;
constexpr double kMaxZoom = 64.0;
}  // namespace

ImageView::ImageView(QWidget* parent) : QGraphicsView(parent) {
  setObjectName("imageView");
  auto* scene = new QGraphicsScene(this);
  setScene(scene);
  pixmap_ = scene->addPixmap(QPixmap());
  pixmap_->setTransformationMode(Qt::FastTransformation);  // zoomed pixels stay crisp
  hint_ = scene->addSimpleText(tr("No frame to show"));
  hint_->setBrush(palette().color(QPalette::PlaceholderText));
  setDragMode(QGraphicsView::ScrollHandDrag);
  setTransformationAnchor(QGraphicsView::AnchorUnderMouse);
  setResizeAnchor(QGraphicsView::AnchorViewCenter);
  setBackgroundBrush(palette().color(QPalette::Dark));
  setMinimumSize(200, 150);
  Clear();
}

void ImageView::SetImage(const QImage& image) {
  pixmap_->setPixmap(QPixmap::fromImage(image));
  hint_->setVisible(false);
  has_image_ = !image.isNull();
  scene()->setSceneRect(pixmap_->boundingRect());
  if (fitted_) FitToView();
}

void ImageView::Clear() {
  pixmap_->setPixmap(QPixmap());
  has_image_ = false;
  hint_->setVisible(true);
  scene()->setSceneRect(hint_->boundingRect());
  resetTransform();
  fitted_ = true;
}

void ImageView::FitToView() {
  if (!has_image_) return;
  fitInView(pixmap_, Qt::KeepAspectRatio);
  fitted_ = true;
}

double ImageView::zoom() const { return transform().m11(); }

void ImageView::wheelEvent(QWheelEvent* event) {
  if (!has_image_) return;
  const double notches = event->angleDelta().y() / 120.0;
  const double target = std::clamp(zoom() * std::pow(kZoomStep, notches), kMinZoom, kMaxZoom);
  const double factor = target / zoom();
  scale(factor, factor);
  fitted_ = false;
  event->accept();
}

void ImageView::resizeEvent(QResizeEvent* event) {
  QGraphicsView::resizeEvent(event);
  if (fitted_) FitToView();
}

}  // namespace perch::ui
