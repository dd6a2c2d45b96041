#include "ui/image_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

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

// The overlays as lookup tables into 0xffRRGGBB (QImage::Format_RGB32): a frame is 360 k pixels,
// and a table per frame costs less than a colour computed per pixel.
namespace {

uint32_t Rgb32(int r, int g, int b) { return 0xff000000u | static_cast<uint32_t>(r) << 16 | g << 8 | b; }

// Entry 256 l + g: grey g under label l's colour at kLabelOpacity (kNone: the grey alone).
std::vector<uint32_t> BlendedLabelTable() {
  std::vector<uint32_t> table(256 * (static_cast<int>(LandingLabel::kSafe) + 1));
  for (int l = 0; l <= static_cast<int>(LandingLabel::kSafe); ++l) {
    const QColor c = LabelColour(static_cast<LandingLabel>(l));
    const double a = l == 0 ? 0.0 : kLabelOpacity;
    for (int g = 0; g < 256; ++g) {
      auto mix = [&](int channel) { return static_cast<int>(g * (1 - a) + channel * a); };
      table[256 * l + g] = Rgb32(mix(c.red()), mix(c.green()), mix(c.blue()));
    }
  }
  return table;
}

// OpenCV's colour map as 256 entries.
std::vector<uint32_t> ColourMapTable(int colormap) {
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
  const cv::Mat rgb = ColourMapped(ramp, colormap);
  std::vector<uint32_t> table(256);
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = rgb.at<cv::Vec3b>(0, i);
    table[i] = Rgb32(c[0], c[1], c[2]);
  }
  return table;
}

// The label of each reason byte (0 beyond the reasons).
std::array<uint8_t, 256> LabelOfReasonTable() {
  std::array<uint8_t, 256> table{};
  for (int r = 0; r < kLandingReasonCount; ++r) {
    table[r] = static_cast<uint8_t>(LabelOfReason(static_cast<LandingReason>(r)));
  }
  return table;
}

}  // namespace

void ImageView::Render() {
  if (grey_.empty()) return Clear();
  static const std::vector<uint32_t> blended = BlendedLabelTable();
  static const std::vector<uint32_t> viridis = ColourMapTable(cv::COLORMAP_VIRIDIS);
  static const std::vector<uint32_t> inferno = ColourMapTable(cv::COLORMAP_INFERNO);
  static const std::array<uint8_t, 256> label_of = LabelOfReasonTable();
  const FrameRecord* r = record_.get();
  const bool maps = r && r->has_pair && r->reasons.size() == grey_.size();
  const Overlay overlay = maps ? overlay_ : Overlay::kNone;
  constexpr uint8_t kBelow = static_cast<uint8_t>(LandingLabel::kBelowRooftop);
  // 1/64 px steps to the colour scale's 256 steps over kMaxDisparityShownPx.
  const double disparity_step = 255.0 / (kMaxDisparityShownPx * FrameRecord::kDisparityScale);
  QImage image(grey_.cols, grey_.rows, QImage::Format_RGB32);
  for (int v = 0; v < grey_.rows; ++v) {
    const uint8_t* g = grey_.ptr<uint8_t>(v);
    auto* o = reinterpret_cast<uint32_t*>(image.scanLine(v));
    switch (overlay) {
      case Overlay::kLanding: {
        const uint8_t* reason = r->reasons.ptr<uint8_t>(v);
        for (int u = 0; u < grey_.cols; ++u) o[u] = blended[256 * label_of[reason[u]] + g[u]];
        break;
      }
      case Overlay::kConfidence: {  // black where no rooftop statistic exists
        const uint8_t* reason = r->reasons.ptr<uint8_t>(v);
        const uint8_t* c = r->confidence.ptr<uint8_t>(v);
        for (int u = 0; u < grey_.cols; ++u) o[u] = label_of[reason[u]] > kBelow ? viridis[c[u]] : Rgb32(0, 0, 0);
        break;
      }
      case Overlay::kDisparity: {  // black where nothing was measured
        const uint16_t* d = r->disparity.ptr<uint16_t>(v);
        for (int u = 0; u < grey_.cols; ++u) {
          o[u] = d[u] == 0 ? Rgb32(0, 0, 0) : inferno[std::min(255, static_cast<int>(d[u] * disparity_step + 0.5))];
        }
        break;
      }
      case Overlay::kNone:
        for (int u = 0; u < grey_.cols; ++u) o[u] = 0xff000000u | 0x010101u * g[u];
        break;
    }
  }
  SetImage(image);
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
