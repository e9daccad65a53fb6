// The four plots of the Capture Monitor and its report row, each a widget of its own: the rviz
// panel lays them out (CaptureMonitorView), erfinv_capture --plots renders each to a PNG
// (plot_export.hpp). Each show() refills its series from MonitorPlots.
#pragma once

#include <QLabel>
#include <QWidget>

#include "erfinv_stage/monitor/monitor_plots.hpp"
#include "monitor_chart.hpp"

namespace erfinv_stage {

// 1. x(t) planned / executed / measured, exposure window, trigger edges; executed - planned [um].
class PositionPlotView : public QWidget {
 public:
  explicit PositionPlotView(QWidget* parent = nullptr);
  void show_plots(const MonitorPlots& p);

 private:
  MonitorChart* x_chart_;
  MonitorChart* error_chart_;
  QtCharts::QAreaSeries *window_, *error_window_;
  QtCharts::QLineSeries *planned_, *executed_, *measured_, *rise_, *fall_, *error_, *zero_;
};

// 2. v(t) planned / executed.
class SpeedPlotView : public MonitorChart {
 public:
  explicit SpeedPlotView(QWidget* parent = nullptr);
  void show_plots(const MonitorPlots& p);

 private:
  QtCharts::QAreaSeries* window_;
  QtCharts::QLineSeries *planned_, *executed_;
};

// 3. Lateness per edge (log axis), statistics in the legend, the abort bound as a line.
class LatenessPlotView : public MonitorChart {
 public:
  explicit LatenessPlotView(QWidget* parent = nullptr);
  void show_plots(const MonitorPlots& p);

 private:
  QtCharts::QScatterSeries* edges_;
  QtCharts::QLineSeries* abort_;
};

// 4. The PSFs along the motion [px], the used one filled, L1 distances in the legend.
class PsfPlotView : public MonitorChart {
 public:
  explicit PsfPlotView(QWidget* parent = nullptr);
  void show_plots(const MonitorPlots& p);

 private:
  struct Source {
    QtCharts::QLineSeries* line;
    QtCharts::QAreaSeries* fill;
  };
  Source planned_, executed_, measured_;
};

// The CaptureReport's numbers in one row.
class ReportRowView : public QLabel {
 public:
  explicit ReportRowView(QWidget* parent = nullptr);
  void show_plots(const MonitorPlots& p);
};

}  // namespace erfinv_stage
