#include "plot_views.hpp"

#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "erfinv_stage/monitor_view/monitor_colours.hpp"

using namespace QtCharts;
namespace colours = erfinv_stage::monitor_colours;

namespace erfinv_stage {

namespace {

// Overlapping curves stay visible: the plan widest below, the measurement thinnest on top.
constexpr double kPlannedWidth = 5, kExecutedWidth = 3, kMeasuredWidth = 2;

QColor alpha(QColor c, int a) {
  c.setAlpha(a);
  return c;
}

QString qtext(const std::string& s) { return QString::fromStdString(s); }

}  // namespace

// ---------------------------------------------------------------- 1. position
PositionPlotView::PositionPlotView(QWidget* parent) : QWidget(parent) {
  x_chart_ = new MonitorChart("position x(t)", "t [s]", "x [mm]");
  window_ = x_chart_->add_band("exposure window", alpha(colours::exposure(), 60));
  planned_ = x_chart_->add_line("planned", colours::planned(), kPlannedWidth);
  executed_ = x_chart_->add_line("executed", colours::executed(), kExecutedWidth);
  measured_ = x_chart_->add_line("measured", colours::measured(), kMeasuredWidth);
  rise_ = x_chart_->add_line("trigger edges", colours::exposure(), 2);
  fall_ = x_chart_->add_line("trigger fall", colours::exposure(), 2);
  x_chart_->show_legend(fall_, false);

  error_chart_ = new MonitorChart("", "t [s]", "exec - plan [um]");
  error_window_ = error_chart_->add_band("exposure window", alpha(colours::exposure(), 60));
  zero_ = error_chart_->add_line("0", colours::grid(), 1);
  error_ = error_chart_->add_line("executed - planned", colours::executed(), 1.5);
  error_chart_->show_legend(error_window_, false);
  error_chart_->show_legend(zero_, false);

  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(0);
  layout->addWidget(x_chart_, 3);
  layout->addWidget(error_chart_, 2);
}

void PositionPlotView::show_plots(const MonitorPlots& p) {
  const PositionPlot& pos = p.position;
  x_chart_->set_title(p.capture_id.empty() ? QString("position x(t): waiting for a capture")
                                           : "position x(t), capture " + qtext(p.capture_id));
  MonitorChart::set_curve(planned_, pos.planned);
  MonitorChart::set_curve(executed_, pos.executed);
  MonitorChart::set_curve(measured_, pos.measured);
  x_chart_->show_legend(planned_, !pos.planned.empty());
  x_chart_->show_legend(executed_, !pos.executed.empty());
  x_chart_->show_legend(measured_, !pos.measured.empty());
  x_chart_->show_legend(window_, pos.window.valid());
  x_chart_->show_legend(rise_, !pos.trigger_edges.empty());
  x_chart_->set_ranges(p.t_range, value_range({&pos.planned, &pos.executed, &pos.measured}));
  x_chart_->set_band(window_, pos.window);
  x_chart_->set_vline(rise_, pos.trigger_edges.size() > 0 ? pos.trigger_edges[0] : NAN);
  x_chart_->set_vline(fall_, pos.trigger_edges.size() > 1 ? pos.trigger_edges[1] : NAN);

  MonitorChart::set_curve(error_, pos.error_um);
  error_chart_->show_legend(error_, !pos.error_um.empty());
  error_chart_->set_ranges(p.t_range, value_range({&pos.error_um}));
  error_chart_->set_band(error_window_, pos.window);
  error_chart_->set_hline(zero_, 0.0);
}

// ---------------------------------------------------------------- 2. speed
SpeedPlotView::SpeedPlotView(QWidget* parent) : MonitorChart("speed v(t)", "t [s]", "v [mm/s]", false, parent) {
  window_ = add_band("exposure window", alpha(colours::exposure(), 60));
  planned_ = add_line("planned", colours::planned(), kPlannedWidth);
  executed_ = add_line("executed", colours::executed(), kExecutedWidth - 1.5);
}

void SpeedPlotView::show_plots(const MonitorPlots& p) {
  const SpeedPlot& s = p.speed;
  set_curve(planned_, s.planned);
  set_curve(executed_, s.executed);
  show_legend(planned_, !s.planned.empty());
  show_legend(executed_, !s.executed.empty());
  show_legend(window_, s.window.valid());
  set_ranges(p.t_range, value_range({&s.planned, &s.executed}));
  set_band(window_, s.window);
}

// ---------------------------------------------------------------- 3. lateness
LatenessPlotView::LatenessPlotView(QWidget* parent)
    : MonitorChart("step lateness per edge", "t [s]", "lateness [us] (log; < 1 us at 1)", true, parent) {
  edges_ = add_points("edges", colours::lateness(), 3);
  abort_ = add_line("abort bound", colours::abort_bound(), 2, Qt::DashLine);
}

void LatenessPlotView::show_plots(const MonitorPlots& p) {
  const LatenessPlot& l = p.lateness;
  set_curve(edges_, l.edges, y_floor());
  edges_->setName(l.legend.empty() ? QString("edges") : qtext(l.legend));
  abort_->setName(l.abort_legend.empty() ? QString("abort bound") : qtext(l.abort_legend));
  show_legend(edges_, !l.edges.empty());
  show_legend(abort_, !l.abort_legend.empty());
  double top = 10;
  for (double v : {l.max_us, l.abort_us})
    if (std::isfinite(v)) top = std::max(top, 2 * v);
  set_ranges(p.t_range, {y_floor(), top});
  set_hline(abort_, l.abort_us);
}

// ---------------------------------------------------------------- 4. PSFs
PsfPlotView::PsfPlotView(QWidget* parent)
    : MonitorChart("PSF along the motion", "offset from x_eps [px]", "share per px", false, parent) {
  const auto source = [this](const QColor& c, double width) {
    Source s;
    s.fill = add_fill("used", alpha(c, 70));
    show_legend(s.fill, false);
    s.line = add_line("", c, width);
    return s;
  };
  set_legend_alignment(Qt::AlignRight);  // long entries (the L1 distances): one a line
  // Fills first: every line stays on top of every fill.
  planned_ = source(colours::planned(), kPlannedWidth);
  executed_ = source(colours::executed(), kExecutedWidth);
  measured_ = source(colours::measured(), kMeasuredWidth);
}

void PsfPlotView::show_plots(const MonitorPlots& p) {
  set_title(p.psf.note.empty() ? QString("PSF along the motion")
                               : "PSF along the motion; " + qtext(p.psf.note));
  std::vector<const Curve*> shown;
  Interval x;
  for (auto [source, view] : {std::pair{PsfSource::Expected, &planned_},
                              std::pair{PsfSource::Executed, &executed_},
                              std::pair{PsfSource::Measured, &measured_}}) {
    const auto it = std::find_if(p.psf.curves.begin(), p.psf.curves.end(),
                                 [s = source](const PsfCurve& c) { return c.source == s; });
    const bool have = it != p.psf.curves.end();
    static const Curve none;
    const Curve& c = have ? it->profile : none;
    set_curve(view->line, c);
    set_fill(view->fill, have && it->used ? c : none);
    view->line->setName(have ? qtext(it->legend) : QString());
    show_legend(view->line, have);
    if (!have || c.empty()) continue;
    shown.push_back(&c);
    x.begin = std::isfinite(x.begin) ? std::min(x.begin, c.x.front() - 1) : c.x.front() - 1;
    x.end = std::isfinite(x.end) ? std::max(x.end, c.x.back() + 1) : c.x.back() + 1;
  }
  Interval y = value_range(shown);
  if (y.valid()) y = {0.0, y.end};
  set_ranges(x, y);
}

// ---------------------------------------------------------------- report row
ReportRowView::ReportRowView(QWidget* parent) : QLabel(parent) {
  setTextFormat(Qt::RichText);
  setWordWrap(true);
  setMargin(4);
  setAutoFillBackground(true);
  QPalette pal = palette();
  pal.setColor(QPalette::Window, colours::background());
  pal.setColor(QPalette::WindowText, colours::text());
  setPalette(pal);
}

void ReportRowView::show_plots(const MonitorPlots& p) {
  const ReportRow& r = p.report;
  if (!r.present) {
    setText("<i>report: waiting for the capture's report</i>");
    setToolTip(QString());
    return;
  }
  QString html = r.success ? "<b style='color:#7fdf7f'>captured</b>"
                           : "<b style='color:#ff6060'>failed</b>";
  for (const auto& [label, value] : r.fields)
    html += "&nbsp;&nbsp; <b>" + qtext(label).toHtmlEscaped() + "</b> " + qtext(value).toHtmlEscaped();
  setText(html);
  setToolTip(qtext(r.message));
}

}  // namespace erfinv_stage
