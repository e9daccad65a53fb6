#include "capture_monitor_panel.hpp"

#include <pluginlib/class_list_macros.hpp>
#include <ros/console.h>
#include <rviz/visualization_manager.h>

#include <QDockWidget>
#include <QFormLayout>
#include <QMainWindow>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <utility>

#include "erfinv_stage/monitor_view/capture_monitor_view.hpp"

namespace erfinv_stage {

namespace {

QString join(const std::vector<std::string>& topics) {
  QStringList l;
  for (const std::string& t : topics) l << QString::fromStdString(t);
  return l.join(", ");
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The dock area names of the .rviz file's "Dock Area" (rviz puts every panel on the left).
const std::pair<const char*, Qt::DockWidgetArea> kDockAreas[] = {
    {"left", Qt::LeftDockWidgetArea},
    {"right", Qt::RightDockWidgetArea},
    {"top", Qt::TopDockWidgetArea},
    {"bottom", Qt::BottomDockWidgetArea}};

QString ms(double v) { return std::isfinite(v) ? QString::number(v, 'f', 1) : QString("-"); }

}  // namespace

CaptureMonitorPanel::CaptureMonitorPanel(QWidget* parent) : rviz::Panel(parent) {
  const CaptureMonitorTopics defaults;
  topics_toggle_ = new QToolButton;
  topics_toggle_->setText("topics");
  topics_toggle_->setCheckable(true);
  status_ = new QLabel("waiting for a capture");
  auto* top = new QHBoxLayout;
  top->addWidget(topics_toggle_);
  top->addWidget(status_, 1);

  topics_box_ = new QWidget;
  auto* form = new QFormLayout(topics_box_);
  form->setContentsMargins(0, 0, 0, 0);
  const auto edit = [&](const char* key, const char* label, const QString& value) {
    auto* e = new QLineEdit(value);
    form->addRow(label, e);
    edits_.push_back({key, e});
    connect(e, &QLineEdit::editingFinished, this, &CaptureMonitorPanel::apply_topics);
  };
  edit("Trajectory Topic", "planned trajectory", QString::fromStdString(defaults.trajectory));
  edit("Executed Topic", "executed trajectory", QString::fromStdString(defaults.executed));
  edit("Measured Topic", "measured trajectory", QString::fromStdString(defaults.measured));
  edit("Exposure Topic", "exposure", QString::fromStdString(defaults.exposure));
  edit("Lateness Topic", "edge lateness", QString::fromStdString(defaults.lateness));
  edit("PSF Topics", "PSFs (any source)", join(defaults.psfs));
  edit("Report Topic", "capture report", QString::fromStdString(defaults.report));
  topics_box_->setVisible(false);
  connect(topics_toggle_, &QToolButton::toggled, this, [this](bool on) {
    topics_box_->setVisible(on);
    Q_EMIT configChanged();
  });

  view_ = new CaptureMonitorView;
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  layout->addLayout(top);
  layout->addWidget(topics_box_);
  layout->addWidget(view_, 1);
  setMinimumWidth(480);

  clock_.start();
  connect(&redraw_timer_, &QTimer::timeout, this, &CaptureMonitorPanel::redraw_if_changed);
  redraw_timer_.start(100);
}

CaptureMonitorPanel::~CaptureMonitorPanel() = default;

void CaptureMonitorPanel::onInitialize() {
  connect(vis_manager_, &rviz::VisualizationManager::preUpdate, this, &CaptureMonitorPanel::count_frame);
  apply_topics();
}

CaptureMonitorTopics CaptureMonitorPanel::topics_from_edits() const {
  CaptureMonitorTopics t;
  const auto value = [this](const char* key) {
    for (const TopicEdit& e : edits_)
      if (std::string(e.key) == key) return e.edit->text().trimmed().toStdString();
    return std::string();
  };
  t.trajectory = value("Trajectory Topic");
  t.executed = value("Executed Topic");
  t.measured = value("Measured Topic");
  t.exposure = value("Exposure Topic");
  t.lateness = value("Lateness Topic");
  t.psfs = split_topics(value("PSF Topics"));
  t.report = value("Report Topic");
  return t;
}

void CaptureMonitorPanel::apply_topics() {
  const CaptureMonitorTopics t = topics_from_edits();
  if (feed_) {
    const CaptureMonitorTopics& old = feed_->topics();
    if (old.trajectory == t.trajectory && old.executed == t.executed && old.measured == t.measured &&
        old.exposure == t.exposure && old.lateness == t.lateness && old.psfs == t.psfs &&
        old.report == t.report)
      return;
  }
  feed_.reset();  // unsubscribes
  try {
    feed_ = std::make_unique<CaptureMonitorFeed>(ros::NodeHandle(), t, monitor_);
  } catch (const std::exception& e) {  // a topic name ROS refuses
    status_->setText(QString("<span style='color:#ff6060'>bad topic: %1</span>").arg(e.what()));
    return;
  }
  Q_EMIT configChanged();
}

void CaptureMonitorPanel::count_frame() {
  fps_.tick(clock_.nsecsElapsed() * 1e-9);
  if (clock_.nsecsElapsed() - status_ns_ >= 1000000000) {  // the status line once a second
    status_ns_ = clock_.nsecsElapsed();
    update_status();
  }
}

void CaptureMonitorPanel::redraw_if_changed() {
  if (monitor_.revision() == drawn_revision_) return;
  drawn_revision_ = monitor_.revision();
  if (monitor_.capture_id() != measured_id_) {
    measured_id_ = monitor_.capture_id();
    redraw_ms_.clear();
    fps_.reset();
    summary_logged_ = false;
  }
  QElapsedTimer t;
  t.start();
  MonitorPlots plots;
  try {
    plots = monitor_.plots();
  } catch (const std::exception& e) {  // inputs are checked when taken; never leave a Qt slot
    ROS_WARN_STREAM_THROTTLE(5.0, "capture monitor: cannot draw: " << e.what());
    return;
  }
  view_->show_plots(plots);
  view_->repaint();  // now, so that the time below is the whole redraw
  redraw_ms_.push_back(t.nsecsElapsed() * 1e-6);
  update_status();
  if (plots.report.present && !summary_logged_) log_capture_summary();
}

void CaptureMonitorPanel::update_status() {
  if (!feed_) return;
  QString s = monitor_.capture_id().empty()
                  ? QString("waiting for a capture")
                  : QString("capture %1: %2 messages").arg(QString::fromStdString(monitor_.capture_id()))
                        .arg(feed_->messages());
  if (!redraw_ms_.empty())
    s += QString(" | redraw %1 ms (max %2)").arg(ms(redraw_ms_.back()))
             .arg(ms(*std::max_element(redraw_ms_.begin(), redraw_ms_.end())));
  if (std::isfinite(fps_.rate()))
    s += QString(" | rviz %1 fps (min %2)").arg(fps_.rate(), 0, 'f', 0).arg(fps_.min_rate(), 0, 'f', 0);
  if (!feed_->last_error().empty())
    s += " | <span style='color:#ff6060'>" + QString::fromStdString(feed_->last_error()).toHtmlEscaped() + "</span>";
  status_->setText(s);
}

void CaptureMonitorPanel::log_capture_summary() {
  summary_logged_ = true;
  ROS_INFO_STREAM("capture monitor: capture " << measured_id_ << ": " << redraw_ms_.size()
                  << " redraws of " << view_->width() << " x " << view_->height()
                  << " px, median " << ms(median(redraw_ms_)).toStdString() << " ms, max "
                  << ms(*std::max_element(redraw_ms_.begin(), redraw_ms_.end())).toStdString()
                  << " ms; rviz update loop (one frame each) " << ms(fps_.min_rate()).toStdString()
                  << " fps min, " << ms(fps_.mean_rate()).toStdString()
                  << " fps mean from the capture's first message to its report");
}

void CaptureMonitorPanel::load(const rviz::Config& config) {
  rviz::Panel::load(config);
  for (TopicEdit& e : edits_) {
    QString v;
    if (config.mapGetString(e.key, &v)) e.edit->setText(v);
  }
  bool show = false;
  if (config.mapGetBool("Show Topics", &show)) topics_toggle_->setChecked(show);
  QString area;
  if (config.mapGetString("Dock Area", &area)) move_dock(area);
  apply_topics();
}

QMainWindow* CaptureMonitorPanel::main_window(QDockWidget** dock) const {
  *dock = qobject_cast<QDockWidget*>(parentWidget());
  return *dock ? qobject_cast<QMainWindow*>((*dock)->parentWidget()) : nullptr;
}

void CaptureMonitorPanel::move_dock(const QString& area) {
  // rviz docks every panel on the left; a "QMainWindow State" in the .rviz file (restored
  // after the panels load) still wins over this.
  QDockWidget* dock = nullptr;
  QMainWindow* window = main_window(&dock);
  for (const auto& [name, a] : kDockAreas)
    if (area == name) {
      if (window) window->addDockWidget(a, dock);
      return;
    }
  ROS_WARN_STREAM("capture monitor: Dock Area '" << area.toStdString()
                  << "' is not one of left, right, top, bottom; left as it is");
}

void CaptureMonitorPanel::save(rviz::Config config) const {
  rviz::Panel::save(config);
  for (const TopicEdit& e : edits_) config.mapSetValue(e.key, e.edit->text());
  config.mapSetValue("Show Topics", topics_toggle_->isChecked());
  QDockWidget* dock = nullptr;
  if (const QMainWindow* window = main_window(&dock))
    for (const auto& [name, a] : kDockAreas)
      if (window->dockWidgetArea(dock) == a) config.mapSetValue("Dock Area", name);
}

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::CaptureMonitorPanel, rviz::Panel)
