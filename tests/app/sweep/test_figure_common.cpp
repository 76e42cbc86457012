// What the figures of a sweep share: the line of a fitted flux law, as Fig. 3a and compare draw it.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "app/analysis/fits.h"
#include "app/sweep/figure_common.h"

using namespace saltation::sweep;

TEST(FigureCommon, TheFluxFitLineRunsFromThetaCToTheLastTheta) {
  Eigen::VectorXd p(3);
  p << 0.002, 1.5, 0.006;  // q~0, A, theta_c
  const saltation::plot::Series line = flux_fit_curve(p, 0.1, {200, 35, 35, 255});
  ASSERT_EQ(line.x.size(), 201u);
  ASSERT_EQ(line.y.size(), 201u);
  EXPECT_EQ(line.x.front(), 0.006);
  EXPECT_DOUBLE_EQ(line.x.back(), 0.1);
  for (std::size_t k = 0; k < line.x.size(); ++k)
    EXPECT_EQ(line.y[k], flux_law(line.x[k], 0.002, 1.5, 0.006)) << k;
  EXPECT_EQ(line.color.r, 200);
  // A theta_c at or below 0 (a fit that misfits): the line starts just above 0.
  p(2) = -0.01;
  EXPECT_EQ(flux_fit_curve(p, 0.1, {0, 0, 0, 255}).x.front(), 1e-9);
}
