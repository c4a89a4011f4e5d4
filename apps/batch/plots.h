// apps/batch/plots.h
// The report's plots, drawn with OpenCV (BGR8 images, white background): success
// rates as bars, cumulative distributions as lines, a histogram, and the confusion
// matrix. Small and fixed-size, so a report stays readable at 10,000 frames.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace mv::batch {

struct Bar {
  std::string label;
  double value = 0;  // [0, 1]
  std::string note;  // printed above the bar ("12/15")
};
// Bars of fractions in [0, 1] (a dashed line at `reference` when in (0, 1]).
cv::Mat bar_plot(const std::string& title, const std::vector<Bar>& bars, double reference = 0);

struct Series {
  std::string name;
  std::vector<double> values;  // samples; the plot shows their cumulative distribution
};
// The cumulative distribution of each series over [0, x_max] (x_label with its unit);
// a dashed vertical line at `threshold` when > 0 (the success rule's bound).
cv::Mat cdf_plot(const std::string& title, const std::string& x_label, const std::vector<Series>& series, double x_max, double threshold = 0);

// A histogram of `values` in `bins` bins over [0, max(values)].
cv::Mat histogram_plot(const std::string& title, const std::string& x_label, const std::vector<double>& values, int bins = 30);

// counts[r][c]: rows true, columns named (the last column typically "none").
cv::Mat confusion_plot(const std::vector<std::string>& rows, const std::vector<std::string>& cols, const std::vector<std::vector<int>>& counts);

}  // namespace mv::batch
