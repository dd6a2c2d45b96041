// The image view draws each overlay of a frame record pixel by pixel as the legend says: the
// label colours over the grey image, the confidence in viridis (black off the rooftops), the
// disparity in inferno (black where nothing was measured), or the grey image alone.
#include <gtest/gtest.h>

#include <memory>

#include <QImage>
#include <opencv2/imgproc.hpp>

#include "engine/landing/landing_map.h"
#include "ui/frame_record.h"
#include "ui/image_view.h"

namespace perch::ui {
namespace {

constexpr int kGrey = 100;

QRgb Pixel(const ImageView& view, int u, int v) {
  return view.displayed_image().convertToFormat(QImage::Format_RGB32).pixel(u, v) & 0xffffff;
}

// OpenCV's colour map at `value`, as 0xRRGGBB.
QRgb Mapped(int value, int colormap) {
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(value)), bgr;
  cv::applyColorMap(one, bgr, colormap);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return qRgb(c[2], c[1], c[0]) & 0xffffff;
}

// kGrey under the label's colour at the view's 55 % opacity, each channel truncated.
QRgb Blended(LandingLabel label) {
  const cv::Vec3b bgr = LabelColourBgr(label);
  constexpr double a = 0.55;
  auto mix = [](int channel) { return static_cast<int>(kGrey * (1 - a) + channel * a); };
  return qRgb(mix(bgr[2]), mix(bgr[1]), mix(bgr[0])) & 0xffffff;
}

TEST(ImageViewTest, DrawsEachOverlayFromTheRecordsLayers) {
  auto record = std::make_shared<FrameRecord>();
  record->has_pair = true;
  const cv::Mat grey(1, 4, CV_8UC1, cv::Scalar(kGrey));
  // Pixels: nothing measured; the ground; an obstacle on a roof; a safe pixel.
  record->reasons = (cv::Mat_<uint8_t>(1, 4) << static_cast<int>(LandingReason::kNoDisparity),
                     static_cast<int>(LandingReason::kGround), static_cast<int>(LandingReason::kObstacle),
                     static_cast<int>(LandingReason::kSafe));
  record->confidence = (cv::Mat_<uint8_t>(1, 4) << 0, 200, 40, 230);
  // 0, 56 px (half the colour scale's 112), 112 px and beyond it.
  record->disparity = (cv::Mat_<uint16_t>(1, 4) << 0, 56 * FrameRecord::kDisparityScale,
                       112 * FrameRecord::kDisparityScale, 200 * FrameRecord::kDisparityScale);
  ImageView view;
  view.ShowFrame(grey, record);

  view.SetOverlay(ImageView::Overlay::kLanding);
  EXPECT_EQ(Pixel(view, 0, 0), qRgb(kGrey, kGrey, kGrey) & 0xffffff);  // no label: the image
  EXPECT_EQ(Pixel(view, 1, 0), Blended(LandingLabel::kBelowRooftop));
  EXPECT_EQ(Pixel(view, 2, 0), Blended(LandingLabel::kUnsafe));
  EXPECT_EQ(Pixel(view, 3, 0), Blended(LandingLabel::kSafe));

  view.SetOverlay(ImageView::Overlay::kConfidence);
  EXPECT_EQ(Pixel(view, 0, 0), 0u);  // no rooftop statistic: black
  EXPECT_EQ(Pixel(view, 1, 0), 0u);  // the ground too, whatever its confidence byte
  EXPECT_EQ(Pixel(view, 2, 0), Mapped(40, cv::COLORMAP_VIRIDIS));
  EXPECT_EQ(Pixel(view, 3, 0), Mapped(230, cv::COLORMAP_VIRIDIS));

  view.SetOverlay(ImageView::Overlay::kDisparity);
  EXPECT_EQ(Pixel(view, 0, 0), 0u);
  EXPECT_EQ(Pixel(view, 1, 0), Mapped(128, cv::COLORMAP_INFERNO));  // 127.5 rounds up
  EXPECT_EQ(Pixel(view, 2, 0), Mapped(255, cv::COLORMAP_INFERNO));
  EXPECT_EQ(Pixel(view, 3, 0), Mapped(255, cv::COLORMAP_INFERNO));  // saturated

  view.SetOverlay(ImageView::Overlay::kNone);
  for (int u = 0; u < 4; ++u) EXPECT_EQ(Pixel(view, u, 0), qRgb(kGrey, kGrey, kGrey) & 0xffffff);
}

TEST(ImageViewTest, AFrameWithoutMapsShowsTheImageWhateverTheOverlay) {
  const cv::Mat grey = (cv::Mat_<uint8_t>(1, 2) << 0, 255);
  ImageView view;
  view.SetOverlay(ImageView::Overlay::kConfidence);
  view.ShowFrame(grey, nullptr);
  EXPECT_EQ(Pixel(view, 0, 0), 0u);
  EXPECT_EQ(Pixel(view, 1, 0), 0xffffffu);
}

}  // namespace
}  // namespace perch::ui
