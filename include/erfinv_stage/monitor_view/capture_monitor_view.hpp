// The Capture Monitor's plots as one Qt widget: (1) x(t) with executed - planned below it,
// (2) v(t), (3) step lateness, (4) the PSFs, in a 2 x 2 grid, and the report's row under them.
// Qt Charts draws; no ROS, no rviz: the rviz panel (src/rviz/) embeds it and erfinv_capture
// --plots renders the same plots offscreen (plot_export.hpp).
#pragma once

#include <QWidget>

#include <array>

#include "erfinv_stage/monitor/monitor_plots.hpp"

namespace erfinv_stage {

class PositionPlotView;
class SpeedPlotView;
class LatenessPlotView;
class PsfPlotView;
class ReportRowView;

class CaptureMonitorView : public QWidget {
 public:
  explicit CaptureMonitorView(QWidget* parent = nullptr);
  // Refills every plot; Qt repaints on its next paint event (or repaint() now).
  void show_plots(const MonitorPlots& plots);
  // The four plots, in the order above (for tests and exports).
  std::array<QWidget*, 4> plot_widgets() const;

 private:
  PositionPlotView* position_;
  SpeedPlotView* speed_;
  LatenessPlotView* lateness_;
  PsfPlotView* psf_;
  ReportRowView* report_;
};

}  // namespace erfinv_stage
