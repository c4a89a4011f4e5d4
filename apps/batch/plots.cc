#include "apps/batch/plots.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mv::batch {
namespace {

const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kBlue(200, 120, 30), kRed(60, 60, 210);
const cv::Scalar kColours[] = {{200, 120, 30}, {60, 60, 210}, {60, 160, 60}, {160, 80, 160}, {30, 160, 200}, {120, 120, 120}};

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45, cv::Scalar colour = kInk) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

std::string fixed(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

void dashed(cv::Mat& img, cv::Point a, cv::Point b, cv::Scalar colour) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  for (double t = 0; t < len; t += 10) {
    const double t2 = std::min(len, t + 5);
    cv::line(img, a + (b - a) * (t / len), a + (b - a) * (t2 / len), colour, 1, cv::LINE_AA);
  }
}

// The plot area of a 640 x 360 image: left 60, right 20, top 40, bottom 60.
struct Frame {
  cv::Mat img = cv::Mat(360, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Rect area{60, 40, 560, 260};
  int x(double f) const { return area.x + static_cast<int>(std::lround(f * area.width)); }
  int y(double f) const { return area.y + area.height - static_cast<int>(std::lround(f * area.height)); }
};

Frame frame(const std::string& title, int y_ticks = 4, double y_max = 1, int y_digits = 2) {
  Frame f;
  text(f.img, title, {10, 22}, 0.55);
  for (int i = 0; i <= y_ticks; ++i) {
    const double v = double(i) / y_ticks;
    cv::line(f.img, {f.area.x, f.y(v)}, {f.area.x + f.area.width, f.y(v)}, kGrid, 1);
    text(f.img, fixed(v * y_max, y_digits), {8, f.y(v) + 4}, 0.4);
  }
  cv::rectangle(f.img, f.area, kInk, 1);
  return f;
}

}  // namespace

cv::Mat bar_plot(const std::string& title, const std::vector<Bar>& bars, double reference) {
  Frame f = frame(title);
  const int n = std::max<int>(1, static_cast<int>(bars.size()));
  const double slot = 1.0 / n;
  for (int i = 0; i < static_cast<int>(bars.size()); ++i) {
    const Bar& b = bars[static_cast<std::size_t>(i)];
    const double v = std::clamp(std::isfinite(b.value) ? b.value : 0.0, 0.0, 1.0);
    const cv::Point lo(f.x(slot * (i + 0.15)), f.y(0)), hi(f.x(slot * (i + 0.85)), f.y(v));
    cv::rectangle(f.img, cv::Rect(lo.x, hi.y, std::max(1, hi.x - lo.x), std::max(1, lo.y - hi.y)), kBlue, cv::FILLED);
    text(f.img, b.note, {lo.x, hi.y - 5}, 0.38);
    text(f.img, b.label.substr(0, 14), {lo.x, f.y(0) + 18}, 0.38);
  }
  if (reference > 0 && reference <= 1) dashed(f.img, {f.area.x, f.y(reference)}, {f.area.x + f.area.width, f.y(reference)}, kRed);
  return f.img;
}

cv::Mat cdf_plot(const std::string& title, const std::string& x_label, const std::vector<Series>& series, double x_max, double threshold) {
  Frame f = frame(title);
  x_max = x_max > 0 && std::isfinite(x_max) ? x_max : 1;
  for (int i = 0; i <= 4; ++i) text(f.img, fixed(x_max * i / 4, 2), {f.x(i / 4.0) - 10, f.y(0) + 18}, 0.38);
  text(f.img, x_label, {f.area.x + f.area.width / 2 - 40, f.y(0) + 40}, 0.42);
  for (std::size_t s = 0; s < series.size(); ++s) {
    std::vector<double> v;
    for (const double x : series[s].values)
      if (std::isfinite(x)) v.push_back(x);
    std::sort(v.begin(), v.end());
    const cv::Scalar colour = kColours[s % 6];
    cv::Point last(f.x(0), f.y(0));
    for (std::size_t i = 0; i < v.size(); ++i) {
      const cv::Point p(f.x(std::min(1.0, v[i] / x_max)), f.y(double(i + 1) / v.size()));
      cv::line(f.img, last, {p.x, last.y}, colour, 2, cv::LINE_AA);
      cv::line(f.img, {p.x, last.y}, p, colour, 2, cv::LINE_AA);
      last = p;
    }
    cv::line(f.img, last, {f.x(1), last.y}, colour, 2, cv::LINE_AA);
    text(f.img, series[s].name + " (" + std::to_string(v.size()) + ")", {f.area.x + 10, f.area.y + 18 + 16 * static_cast<int>(s)}, 0.42, colour);
  }
  if (threshold > 0 && threshold < x_max) dashed(f.img, {f.x(threshold / x_max), f.area.y}, {f.x(threshold / x_max), f.y(0)}, kRed);
  return f.img;
}

cv::Mat histogram_plot(const std::string& title, const std::string& x_label, const std::vector<double>& values, int bins) {
  std::vector<double> v;
  for (const double x : values)
    if (std::isfinite(x)) v.push_back(x);
  const double top = v.empty() ? 1 : std::max(1e-9, *std::max_element(v.begin(), v.end()));
  bins = std::max(1, bins);
  std::vector<int> counts(static_cast<std::size_t>(bins), 0);
  for (const double x : v) ++counts[static_cast<std::size_t>(std::min(bins - 1, static_cast<int>(x / top * bins)))];
  const int most = std::max(1, *std::max_element(counts.begin(), counts.end()));
  Frame f = frame(title, std::min(4, most), most, 0);
  for (int b = 0; b < bins; ++b) {
    const double h = double(counts[static_cast<std::size_t>(b)]) / most;
    const cv::Point lo(f.x(double(b) / bins) + 1, f.y(0)), hi(f.x(double(b + 1) / bins) - 1, f.y(h));
    if (counts[static_cast<std::size_t>(b)] > 0) cv::rectangle(f.img, cv::Rect(lo.x, hi.y, std::max(1, hi.x - lo.x), std::max(1, lo.y - hi.y)), kBlue, cv::FILLED);
  }
  for (int i = 0; i <= 4; ++i) text(f.img, fixed(top * i / 4, 2), {f.x(i / 4.0) - 10, f.y(0) + 18}, 0.38);
  text(f.img, x_label, {f.area.x + f.area.width / 2 - 40, f.y(0) + 40}, 0.42);
  return f.img;
}

cv::Mat confusion_plot(const std::vector<std::string>& rows, const std::vector<std::string>& cols, const std::vector<std::vector<int>>& counts) {
  // The margins fit the longest row and column names.
  const auto widest = [](const std::vector<std::string>& names) {
    int w = 0, base = 0;
    for (const std::string& n : names) w = std::max(w, cv::getTextSize(n, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base).width);
    return w;
  };
  const int cell = 44, left = std::max(60, widest(rows) + 20), top = std::max(60, widest(cols) + 30);
  cv::Mat img(top + cell * static_cast<int>(rows.size()) + 20, left + cell * static_cast<int>(cols.size()) + 20, CV_8UC3,
              cv::Scalar(255, 255, 255));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    int total = 0;
    for (std::size_t c = 0; c < cols.size() && c < counts[r].size(); ++c) total += counts[r][c];
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const int n = c < counts[r].size() ? counts[r][c] : 0;
      const cv::Rect box(left + cell * static_cast<int>(c), top + cell * static_cast<int>(r), cell, cell);
      const int shade = total ? 255 - static_cast<int>(200.0 * n / total) : 255;
      cv::rectangle(img, box, r == c ? cv::Scalar(shade, 255, shade) : cv::Scalar(shade, shade, 255), cv::FILLED);
      cv::rectangle(img, box, cv::Scalar(180, 180, 180), 1);
      if (n) text(img, std::to_string(n), {box.x + 8, box.y + 28}, 0.55, cv::Scalar(0, 0, 0));
    }
    text(img, rows[r], {8, top + cell * static_cast<int>(r) + 28}, 0.5, cv::Scalar(0, 0, 0));
  }
  for (std::size_t c = 0; c < cols.size(); ++c) {
    cv::Mat label(30, top - 10, CV_8UC3, cv::Scalar(255, 255, 255));
    text(label, cols[c], {2, 20}, 0.5, cv::Scalar(0, 0, 0));
    cv::Mat turned;
    cv::rotate(label, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    turned.copyTo(img(cv::Rect(left + cell * static_cast<int>(c) + 7, 5, turned.cols, turned.rows)));
  }
  text(img, "true (rows) / named (columns)", {8, 20}, 0.4, cv::Scalar(0, 0, 0));
  return img;
}

}  // namespace mv::batch
