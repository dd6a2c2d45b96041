#include "engine/core/statistics.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace perch {
namespace {

TEST(StatisticsTest, PercentileIsTheElementOfRankFloorQN) {
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_EQ(Median({3, 1, 2}), 2);
  EXPECT_EQ(Median({4, 1, 3, 2}), 3);  // the upper median
  EXPECT_EQ(Percentile({5, 1, 4, 2, 3}, 0.0), 1);
  EXPECT_EQ(Percentile({5, 1, 4, 2, 3}, 1.0), 5);
}

TEST(StatisticsTest, AnEvenSampleHoldsAShortStreamWhole) {
  EvenSample<int> sample(8);
  for (int i = 0; i < 8; ++i) sample.Add(i);
  EXPECT_EQ(sample.values(), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(sample.stride(), 1u);
}

// Past its capacity it holds every stride-th value of the stream, from the first, with the
// smallest power-of-two stride that keeps it within capacity.
TEST(StatisticsTest, AnEvenSampleThinsALongStreamEvenlyWithinItsCapacity) {
  for (int n : {9, 16, 17, 100, 1000, 1025}) {
    EvenSample<int> sample(8);
    for (int i = 0; i < n; ++i) sample.Add(i);
    std::size_t stride = 1;
    while ((n + stride - 1) / stride > 8) stride *= 2;
    std::vector<int> expected;
    for (int i = 0; i < n; i += static_cast<int>(stride)) expected.push_back(i);
    EXPECT_EQ(sample.stride(), stride) << n;
    EXPECT_EQ(sample.values(), expected) << n;
    EXPECT_EQ(sample.seen(), static_cast<std::size_t>(n));
    EXPECT_LE(sample.values().size(), 8u);
    EXPECT_GT(sample.values().size(), 4u) << n;
  }
}

TEST(StatisticsTest, AnEvenSampleKeepsAStreamsMedian) {
  // A stream whose values rise then fall: a sample of its first part only would miss the median.
  EvenSample<double> sample(1024);
  std::vector<double> all;
  for (int i = 0; i < 100000; ++i) {
    const double x = std::sin(i * 1e-4) * 100;
    all.push_back(x);
    sample.Add(x);
  }
  EXPECT_NEAR(Median(sample.values()), Median(all), 0.5);
}

}  // namespace
}  // namespace perch
