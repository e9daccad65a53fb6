#include "erfinv_stage/monitor_view/plot_export.hpp"

#include <QApplication>
#include <QPixmap>

#include <filesystem>
#include <stdexcept>

#include "erfinv_stage/monitor_view/capture_monitor_view.hpp"

namespace erfinv_stage {

const char* const kPlotNames[4] = {"position", "speed", "lateness", "psf"};

std::vector<std::string> write_plot_pngs(const MonitorPlots& plots, const std::string& dir,
                                         const std::string& prefix, QSize size) {
  if (!QApplication::instance())
    throw std::runtime_error("write_plot_pngs needs a QApplication (QT_QPA_PLATFORM=offscreen without a display)");
  std::filesystem::create_directories(dir);
  // The panel's widgets, each plot on its own at `size`, never shown on a screen.
  CaptureMonitorView view;
  view.show_plots(plots);
  std::vector<std::string> paths;
  const auto widgets = view.plot_widgets();
  for (std::size_t i = 0; i < widgets.size(); ++i) {
    QWidget* w = widgets[i];
    w->setParent(nullptr);
    w->setAttribute(Qt::WA_DontShowOnScreen);
    w->resize(size);
    w->show();
    QApplication::processEvents();
    const std::string path = (std::filesystem::path(dir) / (prefix + kPlotNames[i] + ".png")).string();
    if (!w->grab().save(QString::fromStdString(path), "PNG"))
      throw std::runtime_error("cannot write the plot " + path);
    paths.push_back(path);
    w->hide();
    w->setParent(&view);
  }
  return paths;
}

}  // namespace erfinv_stage
