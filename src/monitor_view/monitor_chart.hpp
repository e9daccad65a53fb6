// One Qt Charts chart of the monitor, styled alike (the monitor's background and text, no
// animation, legend below), with the few things the plots draw: curves, points, a shaded
// x-interval, vertical and horizontal marker lines. Series are created once and refilled with
// replace() on every update (one repaint, no re-layout).
#pragma once

#include <QtCharts/QAreaSeries>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QLogValueAxis>
#include <QtCharts/QScatterSeries>
#include <QtCharts/QValueAxis>

#include <utility>
#include <vector>

#include "erfinv_stage/monitor/monitor_plots.hpp"

namespace erfinv_stage {

class MonitorChart : public QtCharts::QChartView {
 public:
  // log_y: a base-10 logarithmic y axis (values below its floor are drawn at the floor).
  MonitorChart(const QString& title, const QString& x_title, const QString& y_title,
               bool log_y = false, QWidget* parent = nullptr);

  // Series, in drawing order (the later on top). width in px.
  QtCharts::QLineSeries* add_line(const QString& name, const QColor& colour, double width,
                                  Qt::PenStyle style = Qt::SolidLine);
  QtCharts::QScatterSeries* add_points(const QString& name, const QColor& colour, double size);
  // A band over an x-interval, the whole y range, in `colour` (its alpha) with edges of `edge`.
  QtCharts::QAreaSeries* add_band(const QString& name, const QColor& colour);
  // Fills the band under a curve down to y = 0.
  QtCharts::QAreaSeries* add_fill(const QString& name, const QColor& colour);

  void set_title(const QString& title);
  void set_legend_alignment(Qt::Alignment a);  // bottom by default; right: one entry a line
  // Sets the axes' ranges (invalid: 0 .. 1) and refits the bands and marker lines to them.
  void set_ranges(const Interval& x, const Interval& y);
  const Interval& y_range() const { return y_; }
  // Shows or hides a series' legend entry (hidden: helper series, curves without data).
  void show_legend(QtCharts::QAbstractSeries* series, bool visible);

  static void set_curve(QtCharts::QXYSeries* series, const Curve& c, double floor = -1e300);
  // A vertical line at x over the whole y range (empty when x is NaN).
  void set_vline(QtCharts::QLineSeries* series, double x);
  // A horizontal line at y over the whole x range (empty when y is NaN).
  void set_hline(QtCharts::QLineSeries* series, double y);
  void set_band(QtCharts::QAreaSeries* band, const Interval& x);
  void set_fill(QtCharts::QAreaSeries* fill, const Curve& c);

  double y_floor() const { return log_y_ ? 1.0 : -1e300; }

 private:
  void attach(QtCharts::QAbstractSeries* s);
  void set_marker(QtCharts::QLineSeries* series, double at, bool vertical);
  void refit();
  void apply_legend();
  std::vector<std::pair<QtCharts::QAbstractSeries*, bool>> legend_;  // each series' marker shown?

  QtCharts::QChart* chart_;
  QtCharts::QAbstractAxis* x_axis_;
  QtCharts::QAbstractAxis* y_axis_;
  bool log_y_;
  Interval x_{0, 1}, y_{0, 1};
  struct Marker {
    QtCharts::QLineSeries* series;
    double at;
    bool vertical;
  };
  std::vector<Marker> markers_;
  struct Band {
    QtCharts::QAreaSeries* series;
    Interval x;
  };
  std::vector<Band> bands_;
};

// [lo, hi] of the y values of the curves (NaN ignored), widened by `margin` of the span on both
// sides (a flat curve: +-10 % of its value, +-1 at 0); invalid when no curve has a finite value.
Interval value_range(const std::vector<const Curve*>& curves, double margin = 0.05);

}  // namespace erfinv_stage
