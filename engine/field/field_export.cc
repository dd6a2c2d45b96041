#include "engine/field/field_export.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <zlib.h>

namespace perch {

std::string FieldCsv(const std::vector<TopCell>& top) {
  std::ostringstream out;
  out << "ix,iy,x_m,y_m,z_m,mean,support\n";
  char line[160];
  for (const TopCell& c : top) {
    std::snprintf(line, sizeof line, "%d,%d,%.4f,%.4f,%.4f,%.6f,%.6g\n", c.ix, c.iy, c.position_m.x(), c.position_m.y(),
                  c.position_m.z(), c.mean, c.support);
    out << line;
  }
  return out.str();
}

namespace {

// One VTK XML data array, as the appended section holds it when compressed with zlib: the
// header (UInt64: the number of blocks, the block size, the last block's size when shorter, 0
// when full, and each block's compressed size), then the blocks (VTK's XML file formats).
std::string ZlibBlocks(const std::vector<float>& values) {
  constexpr std::size_t kBlockBytes = 1 << 15;  // VTK's writers' default
  const char* bytes = reinterpret_cast<const char*>(values.data());
  const std::size_t size = values.size() * sizeof(float);
  const std::size_t blocks = (size + kBlockBytes - 1) / kBlockBytes;
  std::vector<uint64_t> header{blocks, kBlockBytes, size % kBlockBytes};
  std::string data;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t n = std::min(kBlockBytes, size - b * kBlockBytes);
    uLongf packed = compressBound(static_cast<uLong>(n));
    std::string block(packed, '\0');
    compress2(reinterpret_cast<Bytef*>(block.data()), &packed, reinterpret_cast<const Bytef*>(bytes + b * kBlockBytes),
              static_cast<uLong>(n), Z_DEFAULT_COMPRESSION);
    block.resize(packed);
    header.push_back(packed);
    data += block;
  }
  return std::string(reinterpret_cast<const char*>(header.data()), header.size() * sizeof(uint64_t)) + data;
}

}  // namespace

std::string FieldVtkImage(const std::vector<TopCell>& top, double cell_m) {
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1;
  for (const TopCell& c : top) {
    if (x1 < x0) {
      x0 = x1 = c.ix;
      y0 = y1 = c.iy;
    }
    x0 = std::min(x0, c.ix);
    x1 = std::max(x1, c.ix);
    y0 = std::min(y0, c.iy);
    y1 = std::max(y1, c.iy);
  }
  const int nx = x1 - x0 + 1, ny = y1 - y0 + 1;
  const std::size_t points = nx > 0 && ny > 0 ? static_cast<std::size_t>(nx) * ny : 0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> mean(points, nan), support(points, 0.0f), height(points, nan);
  for (const TopCell& c : top) {
    const std::size_t i = static_cast<std::size_t>(c.iy - y0) * nx + (c.ix - x0);
    mean[i] = static_cast<float>(c.mean);
    support[i] = static_cast<float>(c.support);
    height[i] = static_cast<float>(c.position_m.z());
  }
  // Point data over the cells' extent (an empty extent for an empty field), appended raw.
  char extent[96] = "0 -1 0 -1 0 0";
  if (points) std::snprintf(extent, sizeof extent, "%d %d %d %d 0 0", x0, x1, y0, y1);
  std::string appended, arrays;
  for (const auto& [name, values] : {std::pair<const char*, const std::vector<float>*>{"mean", &mean},
                                     {"support", &support},
                                     {"height_m", &height}}) {
    char line[160];
    std::snprintf(line, sizeof line, "        <DataArray type=\"Float32\" Name=\"%s\" format=\"appended\" offset=\"%zu\"/>\n",
                  name, appended.size());
    arrays += line;
    appended += ZlibBlocks(*values);
  }
  std::ostringstream out;
  out.precision(17);
  out << "<?xml version=\"1.0\"?>\n"
      << "<!-- Perch landing-confidence field: top surface mean, support (K_T) and height -->\n"
      << "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" "
         "compressor=\"vtkZLibDataCompressor\">\n"
      << "  <ImageData WholeExtent=\"" << extent << "\" Origin=\"0 0 0\" Spacing=\"" << cell_m << " " << cell_m
      << " 1\">\n"
      << "    <Piece Extent=\"" << extent << "\">\n"
      << "      <PointData Scalars=\"mean\">\n"
      << arrays << "      </PointData>\n"
      << "    </Piece>\n"
      << "  </ImageData>\n"
      << "  <AppendedData encoding=\"raw\">\n   _" << appended << "\n  </AppendedData>\n"
      << "</VTKFile>\n";
  return out.str();
}

namespace {

// The cells' index range: x0, x1, y0, y1 (inclusive). `top` is not empty.
std::array<int, 4> CellExtent(const std::vector<TopCell>& top) {
  std::array<int, 4> e{top[0].ix, top[0].ix, top[0].iy, top[0].iy};
  for (const TopCell& c : top) {
    e[0] = std::min(e[0], c.ix);
    e[1] = std::max(e[1], c.ix);
    e[2] = std::min(e[2], c.iy);
    e[3] = std::max(e[3], c.iy);
  }
  return e;
}

}  // namespace

cv::Mat RenderFieldTopView(const std::vector<TopCell>& top, const std::vector<LandingCandidate>& candidates,
                           const std::optional<LandingSite>& site, const std::optional<Eigen::Vector3d>& interest_point_m,
                           double cell_m, int pixels_per_cell) {
  if (top.empty()) return cv::Mat(1, 1, CV_8UC3, cv::Scalar(0, 0, 0));
  const auto [x0, x1, y0, y1] = CellExtent(top);
  const int nx = x1 - x0 + 1, ny = y1 - y0 + 1;
  const int k = std::max(1, std::min(pixels_per_cell, 2000 / std::max(nx, ny)));
  // North up: image row 0 is the largest y.
  auto pixel = [&](double x_m, double y_m) {
    return cv::Point(static_cast<int>(std::lround((x_m / cell_m - x0 + 0.5) * k)),
                     static_cast<int>(std::lround((y1 - y_m / cell_m + 0.5) * k)));
  };
  cv::Mat mean(ny, nx, CV_8UC1, cv::Scalar(0)), known(ny, nx, CV_8UC1, cv::Scalar(0));
  for (const TopCell& c : top) {
    mean.at<uint8_t>(y1 - c.iy, c.ix - x0) = cv::saturate_cast<uint8_t>(255 * c.mean);
    known.at<uint8_t>(y1 - c.iy, c.ix - x0) = 255;
  }
  cv::Mat coloured;
  cv::applyColorMap(mean, coloured, cv::COLORMAP_VIRIDIS);
  coloured.setTo(cv::Scalar(0, 0, 0), known == 0);
  cv::Mat out;
  cv::resize(coloured, out, cv::Size(nx * k, ny * k), 0, 0, cv::INTER_NEAREST);
  // Candidates: the outline of their union, in white.
  cv::Mat is_candidate(ny, nx, CV_8UC1, cv::Scalar(0));
  for (const LandingCandidate& c : candidates) {
    if (c.ix >= x0 && c.ix <= x1 && c.iy >= y0 && c.iy <= y1) is_candidate.at<uint8_t>(y1 - c.iy, c.ix - x0) = 255;
  }
  cv::Mat big, eroded;
  cv::resize(is_candidate, big, out.size(), 0, 0, cv::INTER_NEAREST);
  cv::erode(big, eroded, cv::Mat());
  out.setTo(cv::Scalar(255, 255, 255), big & ~eroded);
  if (site) cv::circle(out, pixel(site->cell.position_m.x(), site->cell.position_m.y()), std::max(4, 2 * k), cv::Scalar(0, 0, 255), -1);
  if (interest_point_m) {
    cv::drawMarker(out, pixel(interest_point_m->x(), interest_point_m->y()), cv::Scalar(0, 0, 255), cv::MARKER_CROSS,
                   std::max(12, 6 * k), 2);
  }
  return out;
}

cv::Mat RenderFieldOverOrthophoto(const Orthophoto& ortho, const std::vector<TopCell>& top,
                                  const std::vector<LandingCandidate>& candidates,
                                  const std::optional<LandingSite>& site, double cell_m) {
  cv::Mat out;
  cv::cvtColor(ortho.grey, out, cv::COLOR_GRAY2BGR);
  if (top.empty()) return out;
  // The field's cells on a dense grid: the mean (-1: no data) and whether a candidate.
  const auto [x0, x1, y0, y1] = CellExtent(top);
  const int nx = x1 - x0 + 1, ny = y1 - y0 + 1;
  cv::Mat mean(ny, nx, CV_32FC1, cv::Scalar(-1)), candidate(ny, nx, CV_8UC1, cv::Scalar(0));
  for (const TopCell& c : top) mean.at<float>(c.iy - y0, c.ix - x0) = static_cast<float>(c.mean);
  for (const LandingCandidate& c : candidates) {
    if (c.ix >= x0 && c.ix <= x1 && c.iy >= y0 && c.iy <= y1) candidate.at<uint8_t>(c.iy - y0, c.ix - x0) = 1;
  }
  cv::Mat levels(1, 256, CV_8UC1), palette;
  for (int i = 0; i < 256; ++i) levels.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
  cv::applyColorMap(levels, palette, cv::COLORMAP_VIRIDIS);
  auto cell_of = [&](int row, int col, int* cx, int* cy) {
    const double x = ortho.x_min + (col + 0.5) * ortho.pixel_m, y = ortho.y_max - (row + 0.5) * ortho.pixel_m;
    *cx = static_cast<int>(std::floor(x / cell_m + 0.5)) - x0;
    *cy = static_cast<int>(std::floor(y / cell_m + 0.5)) - y0;
    return *cx >= 0 && *cy >= 0 && *cx < nx && *cy < ny;
  };
  constexpr double kAlpha = 0.45;  // the field's share of a pixel: the photo stays readable
  cv::Mat is_candidate(out.rows, out.cols, CV_8UC1, cv::Scalar(0));
  for (int row = 0; row < out.rows; ++row) {
    for (int col = 0; col < out.cols; ++col) {
      int cx, cy;
      if (!cell_of(row, col, &cx, &cy)) continue;
      if (candidate.at<uint8_t>(cy, cx)) is_candidate.at<uint8_t>(row, col) = 255;
      const float m = mean.at<float>(cy, cx);
      if (m < 0) continue;
      const cv::Vec3b colour = palette.at<cv::Vec3b>(0, cv::saturate_cast<uint8_t>(255 * m));
      cv::Vec3b& p = out.at<cv::Vec3b>(row, col);
      for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uint8_t>((1 - kAlpha) * p[k] + kAlpha * colour[k]);
    }
  }
  // The candidates' outline: a candidate pixel with a neighbour outside the candidates.
  cv::Mat eroded;
  cv::erode(is_candidate, eroded, cv::Mat());
  out.setTo(cv::Scalar(255, 255, 255), is_candidate & ~eroded);
  if (site) {
    const cv::Point centre(static_cast<int>((site->cell.position_m.x() - ortho.x_min) / ortho.pixel_m),
                           static_cast<int>((ortho.y_max - site->cell.position_m.y()) / ortho.pixel_m));
    cv::circle(out, centre, std::max(6, out.cols / 150), cv::Scalar(0, 0, 255), 2);
  }
  return out;
}

}  // namespace perch
