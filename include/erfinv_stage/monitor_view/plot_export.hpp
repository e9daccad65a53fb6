// The Capture Monitor's four plots as PNG files, drawn by the panel's own widgets
// (CaptureMonitorView's plots) off screen: a saved capture can be looked at without rviz.
// Needs a QApplication; with no display set QT_QPA_PLATFORM=offscreen before creating it.
#pragma once

#include <QSize>

#include <string>
#include <vector>

#include "erfinv_stage/monitor/monitor_plots.hpp"

namespace erfinv_stage {

// The file names, in plot order: position, speed, lateness, psf (each "<prefix><name>.png").
extern const char* const kPlotNames[4];

// Writes the four plots into dir (created if missing), each at `size`; returns the paths.
// Throws std::runtime_error naming the file when one cannot be written.
std::vector<std::string> write_plot_pngs(const MonitorPlots& plots, const std::string& dir,
                                         const std::string& prefix = "",
                                         QSize size = QSize(900, 560));

}  // namespace erfinv_stage
