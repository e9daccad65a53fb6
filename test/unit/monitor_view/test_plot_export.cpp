// The Capture Monitor's drawing code, off screen (Qt's offscreen platform): write_plot_pngs
// writes the four plots, each curve in its colour (monitor_colours.hpp), and a curve without
// data draws nothing of its colour. The rviz check (test/checks/rviz_monitor.sh) counts the
// same colours in the live panel.
#include <gtest/gtest.h>

#include <QApplication>
#include <QImage>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "erfinv_stage/monitor_view/capture_monitor_view.hpp"
#include "erfinv_stage/monitor_view/monitor_colours.hpp"
#include "erfinv_stage/monitor_view/plot_export.hpp"

using namespace erfinv_stage;

namespace {

QApplication& app() {
  static int argc = 1;
  static char name[] = "test_monitor_view";
  static char* argv[] = {name, nullptr};
  setenv("QT_QPA_PLATFORM", "offscreen", 1);
  static QApplication a(argc, argv);
  return a;
}

// Pixels whose every channel is within 40 of `c` (antialiased edges excluded).
int count(const QImage& img, const QColor& c) {
  int n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const QColor p = img.pixelColor(x, y);
      if (std::abs(p.red() - c.red()) <= 40 && std::abs(p.green() - c.green()) <= 40 &&
          std::abs(p.blue() - c.blue()) <= 40)
        ++n;
    }
  return n;
}

Curve line(double x0, double x1, double y0, double y1, int n = 200) {
  Curve c;
  for (int i = 0; i < n; ++i) {
    const double s = i / (n - 1.0);
    c.x.push_back(x0 + s * (x1 - x0));
    c.y.push_back(y0 + s * (y1 - y0));
  }
  return c;
}

MonitorPlots plots_with_everything() {
  MonitorPlots p;
  p.capture_id = "c1";
  p.t_range = {0, 2};
  p.position.planned = line(0, 2, 0, 120);
  p.position.executed = line(0, 2, 0, 119);
  p.position.measured = line(0.5, 1.5, 30, 90);
  p.position.error_um = line(0, 2, 0, 5);
  p.position.window = {0.75, 1.25};
  p.position.trigger_edges = {0.76, 1.26};
  p.speed.planned = line(0, 2, 60, 60);
  p.speed.executed = line(0, 2, 50, 70);
  p.speed.window = p.position.window;
  p.lateness.edges = line(0, 2, 2, 300);
  p.lateness.max_us = 300;
  p.lateness.abort_us = 20000;
  p.lateness.legend = "200 edges";
  p.lateness.abort_legend = "abort bound 2e+04 us";
  PsfCurve planned;
  planned.source = PsfSource::Expected;
  planned.profile = line(-20, 20, 0.02, 0.03, 41);
  planned.legend = "planned";
  PsfCurve measured = planned;
  measured.source = PsfSource::Measured;
  measured.used = true;
  measured.legend = "measured (used)";
  p.psf.curves = {planned, measured};
  p.report.present = true;
  p.report.success = true;
  p.report.fields = {{"profile", "erfinv"}};
  return p;
}

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("test_monitor_view_" + name + "_" +
                                                            std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d.string();
}

}  // namespace

TEST(PlotExport, FourPngsWithEveryCurveInItsColour) {
  app();
  const std::string dir = temp_dir("all");
  const auto paths = write_plot_pngs(plots_with_everything(), dir, "x_", QSize(600, 400));
  ASSERT_EQ(paths.size(), 4u);
  EXPECT_EQ(std::filesystem::path(paths[0]).filename(), "x_position.png");
  EXPECT_EQ(std::filesystem::path(paths[3]).filename(), "x_psf.png");
  const QImage position(QString::fromStdString(paths[0]));
  const QImage speed(QString::fromStdString(paths[1]));
  const QImage lateness(QString::fromStdString(paths[2]));
  const QImage psf(QString::fromStdString(paths[3]));
  ASSERT_EQ(position.size(), QSize(600, 400));
  namespace c = monitor_colours;
  EXPECT_GT(count(position, c::planned()), 300);
  EXPECT_GT(count(position, c::executed()), 300);
  EXPECT_GT(count(position, c::measured()), 100);
  EXPECT_GT(count(position, c::exposure()), 50) << "trigger edges";
  EXPECT_GT(count(speed, c::planned()), 300);
  EXPECT_GT(count(speed, c::executed()), 200);
  EXPECT_GT(count(lateness, c::lateness()), 100) << "edge points";
  EXPECT_GT(count(lateness, c::abort_bound()), 100) << "abort bound line";
  EXPECT_GT(count(psf, c::planned()), 200);
  EXPECT_GT(count(psf, c::measured()), 100);
  EXPECT_GT(count(position, c::background()), 600 * 400 / 2) << "the check finds the panel by it";
  std::filesystem::remove_all(dir);
}

TEST(PlotExport, ACurveWithoutDataDrawsNothingOfItsColour) {
  app();
  MonitorPlots p = plots_with_everything();
  p.position.executed = {};
  p.position.error_um = {};
  p.speed.executed = {};
  p.lateness = {};
  const std::string dir = temp_dir("none");
  const auto paths = write_plot_pngs(p, dir, "", QSize(600, 400));
  namespace c = monitor_colours;
  for (const std::string& path : {paths[0], paths[1], paths[2]})
    EXPECT_LT(count(QImage(QString::fromStdString(path)), c::executed()), 20) << path;
  EXPECT_GT(count(QImage(QString::fromStdString(paths[0])), c::planned()), 300);
  std::filesystem::remove_all(dir);
}

TEST(PlotExport, UnwritableFolderIsAnError) {
  app();
  EXPECT_THROW(write_plot_pngs(plots_with_everything(), "/proc/no_such_dir/plots"), std::exception);
}

TEST(CaptureMonitorView, EmptyPlotsDrawWithoutData) {
  app();
  CaptureMonitorView v;
  v.resize(800, 600);
  v.show_plots(MonitorPlots{});
  const QImage img = v.grab().toImage();
  EXPECT_LT(count(img, monitor_colours::planned()), 20);
}
