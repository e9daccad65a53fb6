// erfinv_stage/CaptureMonitorPanel: an rviz panel that shows what a capture did against time:
// x(t) planned / executed / measured with the exposure window and trigger edges (and executed -
// planned in um), v(t), the step lateness per edge, the PSFs, and the CaptureReport's numbers
// (monitor_view/capture_monitor_view.hpp draws them, monitor/capture_monitor.hpp computes them).
// It translates only: topics -> CaptureMonitor (ros/capture_monitor_feed.hpp) -> the view.
//
// Topics are set in the panel (the "topics" button) and saved in the .rviz file, and so is
// the dock area ("Dock Area": left, right, top, bottom; rviz itself docks panels on the left). The panel
// redraws at most 10 times a second, only when a message changed the capture, and measures its
// redraw time and rviz's update-loop rate (one frame each): shown in its status line and logged
// (rosout, INFO) once per capture when the report comes.
#pragma once

#include <rviz/panel.h>

#include <QElapsedTimer>
#include <QTimer>

#include <cstdint>
#include <memory>
#include <vector>

#include "erfinv_stage/monitor/capture_monitor.hpp"
#include "erfinv_stage/monitor/frame_rate.hpp"
#include "erfinv_stage/ros/capture_monitor_feed.hpp"

class QDockWidget;
class QLabel;
class QMainWindow;
class QLineEdit;
class QToolButton;

namespace erfinv_stage {

class CaptureMonitorView;

class CaptureMonitorPanel : public rviz::Panel {
  Q_OBJECT

 public:
  explicit CaptureMonitorPanel(QWidget* parent = nullptr);
  ~CaptureMonitorPanel() override;

  void onInitialize() override;
  void load(const rviz::Config& config) override;
  void save(rviz::Config config) const override;
  QSize sizeHint() const override { return QSize(780, 860); }

 private Q_SLOTS:
  void apply_topics();       // the edits -> a new feed
  void redraw_if_changed();  // every 100 ms
  void count_frame();        // rviz's preUpdate: once per update loop (one rendered frame)

 private:
  struct TopicEdit {
    const char* key;  // in the .rviz file
    QLineEdit* edit;
  };
  CaptureMonitorTopics topics_from_edits() const;
  void update_status();
  QMainWindow* main_window(QDockWidget** dock) const;  // rviz's window; null outside rviz
  void move_dock(const QString& area);                 // "Dock Area" of the .rviz file
  void log_capture_summary();

  std::vector<TopicEdit> edits_;
  QWidget* topics_box_ = nullptr;
  QToolButton* topics_toggle_ = nullptr;
  QLabel* status_ = nullptr;
  CaptureMonitorView* view_ = nullptr;

  CaptureMonitor monitor_;
  std::unique_ptr<CaptureMonitorFeed> feed_;
  QTimer redraw_timer_;
  std::uint64_t drawn_revision_ = 0;

  // Measurements of the current capture (reset when a new one starts).
  std::string measured_id_;
  bool summary_logged_ = false;
  std::vector<double> redraw_ms_;
  FrameRateMeter fps_{1.0};
  QElapsedTimer clock_;
  qint64 status_ns_ = 0;
};

}  // namespace erfinv_stage
