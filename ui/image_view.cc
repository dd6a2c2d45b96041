#include "ui/image_view.h"

#include <algorithm>
#include <cmath>

#include <QGraphicsPathItem>
#include <QGraphicsPixmapItem>
#include <QGraphicsScene>
#include <QGraphicsSimpleTextItem>
#include <QMouseEvent>
#include <QPainterPath>
#include <QPen>
#include <QWheelEvent>
#include <opencv2/imgproc.hpp>

namespace perch::ui {
namespace {
constexpr double kZoomStep = 1.25;  // per wheel notch
constexpr double kMinZoom = 0.02;
constexpr double kMaxZoom = 64.0;
constexpr double kLabelOpacity = 0.55;  // of the label colours over the grey image
constexpr double kMaxDisparityShownPx = 112;  // the colour scale of the disparity overlay

// The paper's Fig. 2 colours (RGB) by LandingLabel; kNone shows the image.
QColor LabelColour(LandingLabel label) {
  const cv::Vec3b bgr = LabelColourBgr(label);
  return QColor(bgr[2], bgr[1], bgr[0]);
}

const char* ReasonText(LandingReason reason) {
  switch (reason) {
    case LandingReason::kNoDisparity: return "no disparity (nothing measured)";
    case LandingReason::kGround: return "ground: below the cut-off";
    case LandingReason::kImageBorder: return "too small: the footprint leaves the image";
    case LandingReason::kOutsideView: return "too small: the footprint reaches a part of the frame neither view observed";
    case LandingReason::kMissingData: return "missing data: too few disparities in the footprint";
    case LandingReason::kRoofEdge: return "edge: the footprint leaves the roof";
    case LandingReason::kObstacle: return "not planar: an obstacle or a drop in the footprint";
    case LandingReason::kNotPlanar: return "not planar: the height spread is too large";
    case LandingReason::kSafe: return "safe";
  }
  return "";
}

// `values` CV_8UC1 through a perceptually uniform OpenCV colour map into RGB.
cv::Mat ColourMapped(const cv::Mat& values, int colormap) {
  cv::Mat bgr, rgb;
  cv::applyColorMap(values, bgr, colormap);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

QString RampHtml(int colormap, const QString& low, const QString& high) {
  cv::Mat ramp(1, 5, CV_8UC1);
  for (int i = 0; i < 5; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i * 255 / 4);
  const cv::Mat rgb = ColourMapped(ramp, colormap);
  QString cells;
  for (int i = 0; i < 5; ++i) {
    const cv::Vec3b c = rgb.at<cv::Vec3b>(0, i);
    cells += QString("<td bgcolor='#%1%2%3' width='18'>&nbsp;</td>")
                 .arg(c[0], 2, 16, QChar('0')).arg(c[1], 2, 16, QChar('0')).arg(c[2], 2, 16, QChar('0'));
  }
  return QString("<table cellspacing='0'><tr><td>%1&nbsp;</td>%2<td>&nbsp;%3</td></tr></table>").arg(low, cells, high);
}
}  // namespace

ImageView::ImageView(QWidget* parent) : QGraphicsView(parent) {
  setObjectName("imageView");
  auto* scene = new QGraphicsScene(this);
  setScene(scene);
  pixmap_ = scene->addPixmap(QPixmap());
  pixmap_->setTransformationMode(Qt::FastTransformation);  // zoomed pixels stay crisp
  QPainterPath cross;  // the map's best point: a cross 9 px across, white outlined
  cross.moveTo(-4.5, -4.5);
  cross.lineTo(4.5, 4.5);
  cross.moveTo(-4.5, 4.5);
  cross.lineTo(4.5, -4.5);
  best_marker_ = scene->addPath(cross, QPen(Qt::white, 2.0));
  best_marker_->setZValue(1);
  best_marker_->setVisible(false);
  setMouseTracking(true);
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

void ImageView::ShowFrame(const cv::Mat& grey, std::shared_ptr<const FrameRecord> record) {
  grey_ = grey;
  record_ = std::move(record);
  Render();
}

void ImageView::SetOverlay(Overlay overlay) {
  overlay_ = overlay;
  Render();
}

void ImageView::Render() {
  if (grey_.empty()) return Clear();
  cv::Mat rgb;
  cv::cvtColor(grey_, rgb, cv::COLOR_GRAY2RGB);
  const FrameRecord* r = record_.get();
  const bool maps = r && r->has_pair && r->reasons.size() == grey_.size();
  // Each reason's label once per frame, not per pixel (a frame is 360 k pixels).
  LandingLabel label_of[kLandingReasonCount];
  for (int k = 0; k < kLandingReasonCount; ++k) label_of[k] = LabelOfReason(static_cast<LandingReason>(k));
  auto label_at = [&](const uint8_t* reasons, int u) {
    return reasons[u] < kLandingReasonCount ? label_of[reasons[u]] : LandingLabel::kNone;
  };
  if (maps && overlay_ == Overlay::kLanding) {
    QColor colour_of[static_cast<int>(LandingLabel::kSafe) + 1];
    for (int l = 0; l <= static_cast<int>(LandingLabel::kSafe); ++l) colour_of[l] = LabelColour(static_cast<LandingLabel>(l));
    const double a = kLabelOpacity;
    for (int v = 0; v < rgb.rows; ++v) {
      const uint8_t* reasons = r->reasons.ptr<uint8_t>(v);
      cv::Vec3b* o = rgb.ptr<cv::Vec3b>(v);
      for (int u = 0; u < rgb.cols; ++u) {
        const LandingLabel l = label_at(reasons, u);
        if (l == LandingLabel::kNone) continue;
        const QColor& c = colour_of[static_cast<int>(l)];
        o[u] = cv::Vec3b(static_cast<uint8_t>(o[u][0] * (1 - a) + c.red() * a),
                         static_cast<uint8_t>(o[u][1] * (1 - a) + c.green() * a),
                         static_cast<uint8_t>(o[u][2] * (1 - a) + c.blue() * a));
      }
    }
  } else if (maps && overlay_ == Overlay::kConfidence) {
    rgb = ColourMapped(r->confidence, cv::COLORMAP_VIRIDIS);
    for (int v = 0; v < rgb.rows; ++v) {  // black where no rooftop statistic exists
      const uint8_t* reasons = r->reasons.ptr<uint8_t>(v);
      cv::Vec3b* o = rgb.ptr<cv::Vec3b>(v);
      for (int u = 0; u < rgb.cols; ++u) {
        const LandingLabel l = label_at(reasons, u);
        if (l == LandingLabel::kNone || l == LandingLabel::kBelowRooftop) o[u] = cv::Vec3b(0, 0, 0);
      }
    }
  } else if (maps && overlay_ == Overlay::kDisparity) {
    cv::Mat scaled;
    r->disparity.convertTo(scaled, CV_8UC1, 255.0 / (kMaxDisparityShownPx * FrameRecord::kDisparityScale));
    rgb = ColourMapped(scaled, cv::COLORMAP_INFERNO);
    rgb.setTo(cv::Scalar(0, 0, 0), r->disparity == 0);
  }
  const QImage image(rgb.data, rgb.cols, rgb.rows, static_cast<int>(rgb.step), QImage::Format_RGB888);
  SetImage(image.copy());
  best_marker_->setVisible(maps && r->has_best && overlay_ != Overlay::kDisparity);
  if (maps) best_marker_->setPos(r->best_px.x + 0.5, r->best_px.y + 0.5);
}

QString ImageView::LegendHtml() const {
  switch (overlay_) {
    case Overlay::kLanding: {
      QString rows;
      for (LandingLabel l : {LandingLabel::kBelowRooftop, LandingLabel::kUnsafe, LandingLabel::kInsufficientSpace,
                             LandingLabel::kSafe}) {
        rows += QString("<td bgcolor='%1' width='14'>&nbsp;</td><td>&nbsp;%2&nbsp;&nbsp;</td>")
                    .arg(LabelColour(l).name(), tr(LabelName(l)));
      }
      return QString("<table cellspacing='2'><tr>%1<td>✕ best point</td></tr></table>").arg(rows);
    }
    case Overlay::kConfidence: return RampHtml(cv::COLORMAP_VIRIDIS, tr("confidence 0"), "1");
    case Overlay::kDisparity:
      return RampHtml(cv::COLORMAP_INFERNO, tr("disparity 0"), QString("%1 px").arg(kMaxDisparityShownPx));
    case Overlay::kNone: break;
  }
  return tr("camera image");
}

QString ImageView::InspectPixel(int u, int v) const {
  if (!record_ || !record_->has_pair) return {};
  const PixelReading p = ReadPixel(*record_, u, v);
  if (!p.valid) return {};
  QString text = tr("(%1, %2)  %3").arg(u).arg(v).arg(tr(LabelName(p.label)));
  if (p.disparity_px > 0) text += tr(" · disparity %1 px").arg(p.disparity_px, 0, 'f', 2);
  if (p.has_height) text += tr(" · height %1 m").arg(p.height_m, 0, 'f', 2);
  if (p.label == LandingLabel::kUnsafe || p.label == LandingLabel::kInsufficientSpace ||
      p.label == LandingLabel::kSafe) {
    text += tr(" · confidence %1").arg(p.confidence, 0, 'f', 2);
  }
  if (p.label != LandingLabel::kSafe) text += tr(" · why: %1").arg(tr(ReasonText(p.reason)));
  return text;
}

QImage ImageView::displayed_image() const { return pixmap_->pixmap().toImage(); }

void ImageView::mouseMoveEvent(QMouseEvent* event) {
  QGraphicsView::mouseMoveEvent(event);
  const QPointF at = mapToScene(event->position().toPoint());
  const QString text = InspectPixel(static_cast<int>(std::floor(at.x())), static_cast<int>(std::floor(at.y())));
  if (!text.isEmpty()) emit PixelInspected(text);
}

void ImageView::Clear() {
  pixmap_->setPixmap(QPixmap());
  if (best_marker_) best_marker_->setVisible(false);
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
