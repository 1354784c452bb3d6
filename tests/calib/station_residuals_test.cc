// Each station's residual against the pipeline's estimate (calib/station_residuals.h): the
// stations the noise explains sit near the chi distribution's centre, the wrong ones far out,
// left out, each with its reason.
#include "calib/station_residuals.h"

#include "calib/pipeline.h"
#include "sim/station_simulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace eyeloop::calib {
namespace {

using ::testing::HasSubstr;

TEST(StationResidualsTest, OutliersAreFarOutAndSayWhyTheInliersAreNot) {
  sim::StationSimulationOptions simulation;
  simulation.station_count = 20;
  simulation.outlier_fraction = 0.2;
  simulation.seed = 3;
  const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
  const HandEyeEstimate estimate = Calibrate(simulated.stations);
  ASSERT_EQ(estimate.observability, Observability::kFull) << estimate.message;
  ASSERT_EQ(estimate.outlier_reasons.size(), estimate.outliers.size());
  const std::vector<StationResidual> residuals = StationResiduals(simulated.stations, estimate);
  ASSERT_EQ(residuals.size(), simulated.stations.size());
  double inlier_sum = 0.0;
  int inliers = 0;
  for (const StationResidual& residual : residuals) {
    const bool outlier =
        std::count(estimate.outliers.begin(), estimate.outliers.end(), residual.station) > 0;
    EXPECT_EQ(residual.inlier, !outlier) << residual.station;
    if (outlier) {
      EXPECT_GT(residual.mahalanobis, 4.7) << residual.station;
      EXPECT_FALSE(residual.reason.empty());
      EXPECT_THAT(residual.reason, ::testing::AnyOf(HasSubstr("median deviation"),
                                                    HasSubstr("Mahalanobis distance")));
    } else {
      EXPECT_TRUE(residual.reason.empty());
      EXPECT_LT(residual.mahalanobis, 4.7) << residual.station;
      inlier_sum += residual.mahalanobis;
      ++inliers;
    }
  }
  // A chi of 6 degrees of freedom averages 2.35; fitted residuals a little less.
  EXPECT_GT(inlier_sum / inliers, 1.0);
  EXPECT_LT(inlier_sum / inliers, 3.0);
  for (int wrong : simulated.outliers) {
    EXPECT_FALSE(residuals[static_cast<size_t>(wrong)].inlier) << "station " << wrong;
  }
}

TEST(StationResidualsTest, NoneWithoutAMaximumLikelihoodSolution) {
  sim::StationSimulationOptions simulation;
  simulation.station_count = 8;
  const sim::SimulatedStations simulated = sim::SimulateStations(simulation);
  PipelineOptions options;
  options.refine = false;
  EXPECT_TRUE(StationResiduals(simulated.stations, Calibrate(simulated.stations, options)).empty());
}

}  // namespace
}  // namespace eyeloop::calib
