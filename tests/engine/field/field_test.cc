#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "engine/core/options.h"
#include "engine/field/confidence_field.h"
#include "engine/field/field_builder.h"
#include "engine/field/field_export.h"
#include "engine/field/field_sampling.h"
#include "engine/field/scene_model.h"
#include "engine/field/site_selector.h"
#include "tests/support/temp_dir.h"

namespace perch {
namespace {

TEST(FieldOptionsTest, DefaultsAreValidAndRoundTrip) {
  std::string error;
  EXPECT_TRUE(FieldOptions{}.Check(&error)) << error;
  EXPECT_TRUE(SceneModelOptions{}.Check(&error)) << error;
  FieldOptions a;
  a.kernel_sigma_m = 0.3;
  a.site_min_confidence = 0.6;
  FieldOptions b;
  ASSERT_TRUE(OptionsFromJson(OptionsToJson(a), &b).ok());
  EXPECT_EQ(OptionsToJson(a), OptionsToJson(b));
  a.fit_sigma_max_m = a.fit_sigma_min_m;
  EXPECT_FALSE(a.Check(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("fit_sigma_max_m"));
  FieldOptions coarse;
  coarse.kernel_sigma_m = 0.1;
  coarse.cell_m = 0.2;  // the grid cannot resolve the kernel
  EXPECT_FALSE(coarse.Check(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("cell_m"));
}

std::vector<FieldObservation> RandomObservations(int count, int frame, std::mt19937* rng) {
  std::uniform_real_distribution<double> xy(-1.5, 1.5), z(2.8, 3.4), l(0.0, 1.0);
  std::vector<FieldObservation> out;
  for (int i = 0; i < count; ++i) out.push_back({Eigen::Vector3d(xy(*rng), xy(*rng), z(*rng)), l(*rng), frame});
  return out;
}

// Eq. 2 on the grid, added frame by frame, against the sum over every observation at each node.
TEST(ConfidenceFieldTest, IncrementalFieldEqualsBruteForce) {
  std::mt19937 rng(11);
  FieldOptions options;
  const double sigma = 0.2;
  ConfidenceField field(options, sigma);
  std::vector<FieldObservation> all;
  for (int frame = 0; frame < 5; ++frame) {
    const std::vector<FieldObservation> batch = RandomObservations(400, frame, &rng);
    field.Add(batch);
    all.insert(all.end(), batch.begin(), batch.end());
  }
  EXPECT_EQ(field.observations(), 2000);
  int compared = 0, with_data = 0;
  double worst = 0;
  for (int ix = -20; ix <= 20; ix += 1) {
    for (int iy = -20; iy <= 20; iy += 3) {
      for (int iz = 0; iz <= 8; ++iz) {
        const FieldSample s = field.At(ix, iy, iz);
        const FieldSample expected = BruteForceField(all, field.NodePosition(ix, iy, iz), sigma);
        ++compared;
        ASSERT_NEAR(s.support, expected.support, 1e-9) << ix << " " << iy << " " << iz;
        if (expected.support == 0) {
          EXPECT_TRUE(std::isnan(s.mean));
          continue;
        }
        ++with_data;
        worst = std::max(worst, std::abs(s.mean - expected.mean));
      }
    }
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_GT(with_data, compared / 4);  // the comparison covered the data, not empty space
}

TEST(ConfidenceFieldTest, ShuffledOrderGivesTheSameField) {
  std::mt19937 rng(2);
  std::vector<FieldObservation> all = RandomObservations(1500, 0, &rng);
  ConfidenceField a(FieldOptions{}, 0.25), b(FieldOptions{}, 0.25);
  a.Add(all);
  std::shuffle(all.begin(), all.end(), rng);
  for (std::size_t i = 0; i < all.size(); i += 100) {
    b.Add(std::vector<FieldObservation>(all.begin() + i, all.begin() + std::min(all.size(), i + 100)));
  }
  for (int ix = -15; ix <= 15; ix += 2) {
    for (int iz = 3; iz <= 5; ++iz) {
      EXPECT_NEAR(a.At(ix, 1, iz).support, b.At(ix, 1, iz).support, 1e-9);
    }
  }
}

// A surface seen again and again: the field's memory follows the area, not the frame count.
TEST(ConfidenceFieldTest, MemoryIsBoundedByTheExtent) {
  std::mt19937 rng(4);
  ConfidenceField field(FieldOptions{}, 0.2);
  field.Add(RandomObservations(2000, 0, &rng));
  const std::size_t memory = field.memory_bytes(), nodes = field.node_count();
  for (int frame = 1; frame < 50; ++frame) field.Add(RandomObservations(2000, frame, &rng));
  // Only the box's fringe fills in (fifty times the data, a tenth more nodes and memory).
  EXPECT_LE(field.memory_bytes(), memory + memory / 10);
  EXPECT_LE(field.node_count(), nodes + nodes / 10);
}

// Confidence that varies slowly across the roof wants a wider kernel than one that varies fast:
// the leave-one-frame-out fit follows the data's own scale.
TEST(ConfidenceFieldTest, KernelFitFollowsTheScaleOfTheData) {
  auto fitted = [](double period_m) {
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> xy(-3, 3);
    std::normal_distribution<double> noise(0, 0.05);
    std::vector<FieldObservation> data;
    for (int frame = 0; frame < 8; ++frame) {
      for (int i = 0; i < 1500; ++i) {
        const Eigen::Vector3d p(xy(rng), xy(rng), 3.0);
        const double l = 0.5 + 0.5 * std::sin(2 * M_PI * p.x() / period_m) + noise(rng);
        data.push_back({p, std::clamp(l, 0.0, 1.0), frame});
      }
    }
    FieldOptions options;
    return FitKernelSigma(data, options, /*rooftop_z_m=*/1.0);
  };
  const KernelFit fast = fitted(0.8), slow = fitted(4.0);
  EXPECT_GT(slow.sigma_m, fast.sigma_m);
  EXPECT_EQ(fast.errors.size(), fast.candidates_m.size());
  // The chosen candidate has the least error.
  const auto best = std::min_element(fast.errors.begin(), fast.errors.end());
  EXPECT_EQ(fast.candidates_m[best - fast.errors.begin()], fast.sigma_m);
}

// The first frames of an approach over a roof's cluttered edge: open ground all around (l = 0),
// seen sparsely, about a point per square metre a frame, so a narrow kernel finds no weight at
// much of it; and on the roof 3 m up small sites (l = 1, 0.5 m squares) among obstacles. Tested
// on every observation, the ground's gaps would reward a wide kernel, and a plain mean over the
// roof would let the many obstacles outvote the few sites. The fit tests on the roof and weighs
// the sites as much as the obstacles, so it keeps a kernel narrow enough to tell them apart.
// (Each of the two halves alone, or neither, fails the last expectation.)
TEST(ConfidenceFieldTest, KernelFitKeepsFewSitesAmongObstacles) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ground_xy(-30, 30), roof_xy(-3, 3), unit(0, 1);
  std::vector<FieldObservation> data;
  for (int frame = 0; frame < 8; ++frame) {
    for (int i = 0; i < 3000; ++i) data.push_back({Eigen::Vector3d(ground_xy(rng), ground_xy(rng), 0.0), 0.0, frame});
    for (int i = 0; i < 500; ++i) {  // 27 cm apart: a landing map's every 8th pixel from 11 m
      const Eigen::Vector3d p(roof_xy(rng), roof_xy(rng), 3.0);
      // A site in every 2 m square's corner: 6 % of the roof. As a landing map sees them: a
      // site's confidence 0.6-1 and missing from one frame in five; now and then a false site.
      const bool site = std::fmod(p.x() + 3, 2.0) < 0.5 && std::fmod(p.y() + 3, 2.0) < 0.5;
      const bool seen_safe = site ? unit(rng) > 0.2 : unit(rng) < 0.03;
      data.push_back({p, seen_safe ? 0.6 + 0.4 * unit(rng) : 0.0, frame});
    }
  }
  const KernelFit fit = FitKernelSigma(data, FieldOptions{}, /*rooftop_z_m=*/1.0);
  // The least error inside the ladder, at the sites' scale.
  EXPECT_GT(fit.sigma_m, fit.candidates_m.front());
  EXPECT_LT(fit.sigma_m, 0.3);
  // The wide end smooths the sites into their surroundings.
  EXPECT_GT(fit.errors.back(), 1.5 * *std::min_element(fit.errors.begin(), fit.errors.end()));
}

// A long approach over open ground, then the roof: the fit waits for the frames that saw a site
// and keeps only the latest 2 fit_frames of the others.
TEST(FieldBuilderTest, TheFitWaitsForSitesAndTheBufferStaysBounded) {
  std::mt19937 rng(6);
  FieldOptions options;
  options.fit_frames = 3;
  FieldBuilder builder(options, /*rooftop_z_m=*/1.0);
  auto frame = [&](int index, bool site) {
    std::vector<FieldObservation> f = RandomObservations(200, index, &rng);
    for (FieldObservation& o : f) o.confidence = site ? o.confidence : 0.0;
    return f;
  };
  int index = 0;
  for (; index < 10; ++index) EXPECT_FALSE(builder.AddFrame(frame(index, false)));
  EXPECT_EQ(builder.field(), nullptr);
  for (int k = 0; k < 3; ++k, ++index) EXPECT_FALSE(builder.AddFrame(frame(index, true)));
  ASSERT_NE(builder.field(), nullptr);  // the third frame with a site made it
  EXPECT_TRUE(builder.kernel_fitted());
  EXPECT_EQ(builder.field()->kernel_sigma_m(), builder.fit().sigma_m);
  EXPECT_EQ(builder.field()->observations(), (2 * 3 + 3) * 200);  // 6 of the 10 site-less frames dropped
  EXPECT_TRUE(builder.AddFrame(frame(index, true)));
  EXPECT_EQ(builder.field()->observations(), (2 * 3 + 4) * 200);
  // With the kernel given, the first frame makes the field; a run too short for the fit makes
  // it at the end from what there is.
  options.kernel_sigma_m = 0.3;
  FieldBuilder given(options, 1.0);
  given.AddFrame(frame(0, false));
  ASSERT_NE(given.field(), nullptr);
  EXPECT_FALSE(given.kernel_fitted());
  options.kernel_sigma_m = 0;
  FieldBuilder short_run(options, 1.0);
  short_run.AddFrame(frame(0, true));
  EXPECT_EQ(short_run.field(), nullptr);
  short_run.Finish();
  ASSERT_NE(short_run.field(), nullptr);
  EXPECT_EQ(short_run.field()->observations(), 200);
}

// Ground (l = 0) around and under a roof 3 m up (l = 1 on its left half, 0 on its right): the
// top surface is the roof where there is one; the candidates are its left half; the site is the
// candidate nearest the interest point.
class RoofField : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.kernel_sigma_m = 0.2;
    std::vector<FieldObservation> data;
    for (int frame = 0; frame < 3; ++frame) {
      for (double x = -4; x <= 4; x += 0.05) {
        for (double y = -2; y <= 2; y += 0.05) {
          const bool roof = std::abs(x) < 2.5 && std::abs(y) < 1.5;
          data.push_back({Eigen::Vector3d(x, y, roof ? 3.0 : 0.0), roof && x < 0 ? 0.9 : 0.0, frame});
        }
      }
    }
    field_ = std::make_unique<ConfidenceField>(options_, options_.kernel_sigma_m);
    field_->Add(data);
  }
  FieldOptions options_;
  std::unique_ptr<ConfidenceField> field_;
};

TEST_F(RoofField, TopSurfaceIsTheRoofAndTheGroundAroundIt) {
  const std::vector<TopCell> top = field_->TopSurface(options_.site_min_support);
  int roof = 0, ground = 0;
  for (const TopCell& c : top) {
    const bool over_roof = std::abs(c.position_m.x()) < 2.3 && std::abs(c.position_m.y()) < 1.3;
    const bool off_roof = std::abs(c.position_m.x()) > 2.7 || std::abs(c.position_m.y()) > 1.7;
    if (over_roof) {
      EXPECT_NEAR(c.position_m.z(), 3.0, 0.02) << c.position_m.transpose();
      ++roof;
    } else if (off_roof) {
      EXPECT_NEAR(c.position_m.z(), 0.0, 0.02) << c.position_m.transpose();
      ++ground;
    }
  }
  EXPECT_GT(roof, 100);
  EXPECT_GT(ground, 100);
}

TEST_F(RoofField, CandidatesAreTheSafeHalfAndTheSiteIsNearestTheInterestPoint) {
  const std::vector<LandingCandidate> candidates = FindCandidates(field_->TopSurface(options_.site_min_support), options_);
  ASSERT_FALSE(candidates.empty());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const LandingCandidate& c = candidates[i];
    EXPECT_LT(c.position_m.x(), 0.2) << "a candidate on the unsafe half";
    EXPECT_NEAR(c.position_m.z(), 3.0, 0.05);
    EXPECT_GE(c.confidence, options_.site_min_confidence);
    if (i > 0) {
      EXPECT_GE(candidates[i - 1].confidence, c.confidence);  // sorted
    }
  }
  // The interest point off the roof's right edge: the site is the candidate nearest it.
  const Eigen::Vector3d interest(3.0, 1.0, 3.0);
  const std::optional<LandingSite> site = ChooseSite(candidates, interest, field_->cell_m());
  ASSERT_TRUE(site.has_value());
  for (const LandingCandidate& c : candidates) EXPECT_GE((c.position_m - interest).norm() + 1e-12, site->distance_to_interest_m);
  EXPECT_NEAR(site->upper_m.x() - site->lower_m.x(), field_->cell_m(), 1e-12);  // the terminal box
  EXPECT_LE(site->lower_m.x(), site->cell.position_m.x());
  EXPECT_GE(site->upper_m.x(), site->cell.position_m.x());
  // Moved to the other corner, the site follows.
  const std::optional<LandingSite> other = ChooseSite(candidates, Eigen::Vector3d(-3.0, -1.5, 3.0), field_->cell_m());
  ASSERT_TRUE(other.has_value());
  EXPECT_LT(other->cell.position_m.x(), site->cell.position_m.x() - 1.0);
  EXPECT_LT(other->cell.position_m.y(), site->cell.position_m.y() - 1.0);
  EXPECT_FALSE(ChooseSite({}, interest, 0.1).has_value());
}

TEST(SiteSelectorTest, EquallyNearCandidatesGoToTheMoreConfident) {
  std::vector<LandingCandidate> candidates = {{Eigen::Vector3d(1, 0, 0), 0.9, 50, 10, 0},
                                              {Eigen::Vector3d(-1, 0, 0), 0.6, 50, -10, 0}};
  EXPECT_EQ(ChooseSite(candidates, Eigen::Vector3d::Zero(), 0.1)->cell.confidence, 0.9);
  std::swap(candidates[0], candidates[1]);  // the list is sorted by confidence: the order decides
  EXPECT_EQ(ChooseSite(candidates, Eigen::Vector3d::Zero(), 0.1)->cell.confidence, 0.6);
}

TEST_F(RoofField, ExportsNameEveryCell) {
  const std::vector<TopCell> top = field_->TopSurface(0);
  const std::string csv = FieldCsv(top);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(top.size()) + 1);
  EXPECT_EQ(csv.rfind("ix,iy,x_m,y_m,z_m,mean,support\n", 0), 0u);
  const std::string vti = FieldVtkImage(top, field_->cell_m());
  EXPECT_THAT(vti, ::testing::HasSubstr("<VTKFile type=\"ImageData\""));
  EXPECT_THAT(vti, ::testing::HasSubstr("compressor=\"vtkZLibDataCompressor\""));
  for (const char* name : {"mean", "support", "height_m"}) {
    EXPECT_THAT(vti, ::testing::HasSubstr(std::string("Name=\"") + name + "\"")) << name;
  }
}

TEST(FieldSamplingTest, SafePixelsKeepTheirConfidenceAndTheRestAreZero) {
  LandingMap map;
  map.labels = cv::Mat(16, 16, CV_8UC1, cv::Scalar(static_cast<int>(LandingLabel::kSafe)));
  map.reasons = cv::Mat(16, 16, CV_8UC1, cv::Scalar(static_cast<int>(LandingReason::kSafe)));
  map.confidence = cv::Mat(16, 16, CV_32FC1, cv::Scalar(0.8));
  map.world = cv::Mat(16, 16, CV_32FC3, cv::Scalar(1, 2, 3));
  map.labels.at<uint8_t>(4, 12) = static_cast<uint8_t>(LandingLabel::kUnsafe);
  map.labels.at<uint8_t>(12, 4) = static_cast<uint8_t>(LandingLabel::kInsufficientSpace);
  map.reasons.at<uint8_t>(12, 4) = static_cast<uint8_t>(LandingReason::kImageBorder);  // no evidence: skipped
  map.labels.at<uint8_t>(12, 12) = static_cast<uint8_t>(LandingLabel::kNone);
  std::vector<FieldObservation> out;
  SampleLandingMap(map, 7, 8, &out);  // the pixels (4, 4), (12, 4), (4, 12), (12, 12)
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].confidence, 0.8, 1e-6);  // (4, 4): safe
  EXPECT_EQ(out[1].confidence, 0.0);          // (12, 4) in x, y: unsafe
  EXPECT_EQ(out[0].frame, 7);
  EXPECT_EQ(out[0].position_m, Eigen::Vector3d(1, 2, 3));
}

// A roof 2 m up seen in two frames, a stray point in one: the height map has the roof and not
// the stray, a ray from above meets the roof, and the OctoMap file is OctoMap's binary format.
TEST(SceneModelTest, HeightMapRaysAndOctoMapFile) {
  SceneModelOptions options;
  SceneModel scene(options);
  std::vector<Eigen::Vector3f> roof;
  for (float x = -1; x <= 1; x += 0.02f)
    for (float y = -1; y <= 1; y += 0.02f) roof.emplace_back(x, y, 2.0f);
  std::vector<Eigen::Vector3f> with_stray = roof;
  with_stray.emplace_back(0.5f, 0.5f, 4.0f);
  scene.Add(with_stray);
  double z = 0;
  EXPECT_FALSE(scene.HeightAt(0.0, 0.0, &z));  // one frame: nothing is occupied yet
  scene.Add(roof);
  ASSERT_TRUE(scene.HeightAt(0.0, 0.0, &z));
  EXPECT_NEAR(z, 2.0, options.resolution_m + 1e-9);
  ASSERT_TRUE(scene.HeightAt(0.5, 0.5, &z));
  EXPECT_LT(z, 2.2);  // the stray point of one frame is no obstacle
  EXPECT_FALSE(scene.HeightAt(3.0, 3.0, &z));
  Eigen::Vector3d hit;
  ASSERT_TRUE(scene.CastRay(Eigen::Vector3d(0.3, -0.2, 10), Eigen::Vector3d(0, 0, -1), 20, &hit));
  EXPECT_NEAR(hit.z(), 2.0, options.resolution_m);
  EXPECT_FALSE(scene.CastRay(Eigen::Vector3d(5, 5, 10), Eigen::Vector3d(0, 0, -1), 20, &hit));
  EXPECT_GT(scene.occupied_voxels(), 300u);
  EXPECT_EQ(scene.OccupiedCentres().size(), scene.occupied_voxels());
  testing::TempDir dir;
  const std::string path = dir.File("scene.bt");
  ASSERT_TRUE(scene.WriteOctoMap(path).ok());
  std::ifstream in(path);
  std::string first_line;
  std::getline(in, first_line);
  EXPECT_THAT(first_line, ::testing::HasSubstr("Octomap OcTree binary file"));
  const Status bad = scene.WriteOctoMap(dir.File("missing/scene.bt"));
  EXPECT_FALSE(bad.ok());
  EXPECT_THAT(bad.message(), ::testing::HasSubstr("missing/scene.bt"));
}

}  // namespace
}  // namespace perch
