#include "erfinv_stage/monitor_view/capture_monitor_view.hpp"

#include <QGridLayout>

#include "erfinv_stage/monitor_view/monitor_colours.hpp"
#include "plot_views.hpp"

namespace erfinv_stage {

CaptureMonitorView::CaptureMonitorView(QWidget* parent)
    : QWidget(parent),
      position_(new PositionPlotView),
      speed_(new SpeedPlotView),
      lateness_(new LatenessPlotView),
      psf_(new PsfPlotView),
      report_(new ReportRowView) {
  setAutoFillBackground(true);
  QPalette pal = palette();
  pal.setColor(QPalette::Window, monitor_colours::background());
  setPalette(pal);
  auto* grid = new QGridLayout(this);
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setSpacing(2);
  grid->addWidget(position_, 0, 0);
  grid->addWidget(speed_, 0, 1);
  grid->addWidget(lateness_, 1, 0);
  grid->addWidget(psf_, 1, 1);
  grid->addWidget(report_, 2, 0, 1, 2);
  grid->setRowStretch(0, 4);
  grid->setRowStretch(1, 3);
  grid->setColumnStretch(0, 1);
  grid->setColumnStretch(1, 1);
  show_plots(MonitorPlots{});
}

void CaptureMonitorView::show_plots(const MonitorPlots& plots) {
  position_->show_plots(plots);
  speed_->show_plots(plots);
  lateness_->show_plots(plots);
  psf_->show_plots(plots);
  report_->show_plots(plots);
}

std::array<QWidget*, 4> CaptureMonitorView::plot_widgets() const {
  return {position_, speed_, lateness_, psf_};
}

}  // namespace erfinv_stage
