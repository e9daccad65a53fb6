#include "monitor_chart.hpp"

#include <QtCharts/QLegend>
#include <QtCharts/QLegendMarker>
#include <QGraphicsLayout>

#include <algorithm>
#include <cmath>

#include "erfinv_stage/monitor_view/monitor_colours.hpp"

using namespace QtCharts;

namespace erfinv_stage {

namespace {

QFont small_font(int delta = 0) {
  QFont f;
  f.setPointSize(std::max(6, f.pointSize() - 2 + delta));
  return f;
}

void style_axis(QAbstractAxis* a, const QString& title) {
  a->setTitleText(title);
  a->setTitleFont(small_font());
  a->setLabelsFont(small_font());
  a->setTitleBrush(monitor_colours::text());
  a->setLabelsColor(monitor_colours::text());
  a->setGridLineColor(monitor_colours::grid());
  a->setLinePenColor(monitor_colours::grid());
}

}  // namespace

MonitorChart::MonitorChart(const QString& title, const QString& x_title, const QString& y_title,
                           bool log_y, QWidget* parent)
    // The view owns the chart given at construction: a later setChart() only releases the view's
    // default chart, which then leaks (LSan, 24 KB per chart view).
    : QChartView(new QChart, parent), chart_(chart()), log_y_(log_y) {
  chart_->setAnimationOptions(QChart::NoAnimation);
  chart_->setBackgroundBrush(monitor_colours::background());
  chart_->setBackgroundRoundness(0);
  chart_->setPlotAreaBackgroundVisible(false);
  chart_->setMargins(QMargins(4, 2, 4, 2));
  chart_->setTitleFont(small_font(1));
  chart_->setTitleBrush(monitor_colours::text());
  chart_->legend()->setAlignment(Qt::AlignBottom);
  chart_->legend()->setFont(small_font());
  chart_->legend()->setLabelColor(monitor_colours::text());
  set_title(title);
  auto* x = new QValueAxis;
  x->setLabelFormat("%.3g");
  x_axis_ = x;
  if (log_y) {
    auto* y = new QLogValueAxis;
    y->setBase(10);
    y->setLabelFormat("%g");
    y_axis_ = y;
  } else {
    auto* y = new QValueAxis;
    y->setLabelFormat("%.3g");
    y_axis_ = y;
  }
  style_axis(x_axis_, x_title);
  style_axis(y_axis_, y_title);
  chart_->addAxis(x_axis_, Qt::AlignBottom);
  chart_->addAxis(y_axis_, Qt::AlignLeft);
  // No antialiasing: curves keep their exact colours (the rviz check counts them) and a redraw
  // is cheaper.
  setRenderHint(QPainter::Antialiasing, false);
  setBackgroundBrush(monitor_colours::background());
  setFrameShape(QFrame::NoFrame);
  setMinimumSize(160, 120);
}

void MonitorChart::attach(QAbstractSeries* s) {
  chart_->addSeries(s);
  s->attachAxis(x_axis_);
  s->attachAxis(y_axis_);
}

QLineSeries* MonitorChart::add_line(const QString& name, const QColor& colour, double width,
                                    Qt::PenStyle style) {
  auto* s = new QLineSeries;
  s->setName(name);
  QPen pen(colour);
  pen.setWidthF(width);
  pen.setStyle(style);
  pen.setCapStyle(Qt::FlatCap);
  s->setPen(pen);
  attach(s);
  return s;
}

QScatterSeries* MonitorChart::add_points(const QString& name, const QColor& colour, double size) {
  auto* s = new QScatterSeries;
  s->setName(name);
  s->setColor(colour);
  s->setBorderColor(colour);
  s->setMarkerShape(QScatterSeries::MarkerShapeRectangle);
  s->setMarkerSize(size);
  attach(s);
  return s;
}

QAreaSeries* MonitorChart::add_band(const QString& name, const QColor& colour) {
  // An area series does not own its boundary lines (LSan): they are its QObject children.
  auto* band = new QAreaSeries;
  band->setUpperSeries(new QLineSeries(band));
  band->setLowerSeries(new QLineSeries(band));
  band->setName(name);
  band->setBrush(colour);
  band->setPen(Qt::NoPen);
  attach(band);
  bands_.push_back({band, Interval{}});
  return band;
}

QAreaSeries* MonitorChart::add_fill(const QString& name, const QColor& colour) {
  auto* fill = new QAreaSeries;  // its upper line its child, as in add_band
  fill->setUpperSeries(new QLineSeries(fill));
  fill->setName(name);
  fill->setBrush(colour);
  fill->setPen(Qt::NoPen);
  attach(fill);
  return fill;
}

void MonitorChart::set_legend_alignment(Qt::Alignment a) { chart_->legend()->setAlignment(a); }

void MonitorChart::set_title(const QString& title) { chart_->setTitle(title); }

void MonitorChart::show_legend(QAbstractSeries* series, bool visible) {
  const auto it = std::find_if(legend_.begin(), legend_.end(), [&](const auto& l) { return l.first == series; });
  if (it == legend_.end()) legend_.emplace_back(series, visible);
  else it->second = visible;
  apply_legend();
}

void MonitorChart::apply_legend() {
  // Every marker's wish again, then a new layout: once the legend was laid out, a marker shown
  // later stayed hidden, and a relayout alone brought back the hidden helpers' markers.
  for (const auto& [series, visible] : legend_)
    for (QLegendMarker* m : chart_->legend()->markers(series)) m->setVisible(visible);
  if (chart_->legend()->layout()) chart_->legend()->layout()->invalidate();
}

void MonitorChart::set_curve(QXYSeries* series, const Curve& c, double floor) {
  QVector<QPointF> pts;
  pts.reserve(static_cast<int>(c.x.size()));
  for (std::size_t i = 0; i < c.x.size(); ++i)
    if (std::isfinite(c.x[i]) && std::isfinite(c.y[i])) pts.append(QPointF(c.x[i], std::max(c.y[i], floor)));
  series->replace(pts);
}

void MonitorChart::set_marker(QLineSeries* series, double at, bool vertical) {
  auto it = std::find_if(markers_.begin(), markers_.end(), [&](const Marker& m) { return m.series == series; });
  if (it == markers_.end()) it = markers_.insert(markers_.end(), {series, at, vertical});
  it->at = at;
  it->vertical = vertical;
  refit();
}

void MonitorChart::set_vline(QLineSeries* series, double x) { set_marker(series, x, true); }

void MonitorChart::set_hline(QLineSeries* series, double y) { set_marker(series, y, false); }

void MonitorChart::set_band(QAreaSeries* band, const Interval& x) {
  for (Band& b : bands_)
    if (b.series == band) b.x = x;
  refit();
}

void MonitorChart::set_fill(QAreaSeries* fill, const Curve& c) { set_curve(fill->upperSeries(), c); }

void MonitorChart::set_ranges(const Interval& x, const Interval& y) {
  x_ = x.valid() && x.end > x.begin ? x : Interval{0, 1};
  y_ = y.valid() && y.end > y.begin ? y : Interval{log_y_ ? 1.0 : 0.0, log_y_ ? 10.0 : 1.0};
  if (log_y_) y_.begin = std::max(y_.begin, y_floor());
  x_axis_->setRange(x_.begin, x_.end);
  y_axis_->setRange(y_.begin, y_.end);
  refit();
}

void MonitorChart::refit() {
  apply_legend();
  for (const Marker& m : markers_) {
    QVector<QPointF> pts;
    if (std::isfinite(m.at)) {
      if (m.vertical) pts = {QPointF(m.at, y_.begin), QPointF(m.at, y_.end)};
      else pts = {QPointF(x_.begin, m.at), QPointF(x_.end, m.at)};
    }
    m.series->replace(pts);
  }
  for (const Band& b : bands_) {
    QVector<QPointF> lo, hi;
    if (b.x.valid()) {
      lo = {QPointF(b.x.begin, y_.begin), QPointF(b.x.end, y_.begin)};
      hi = {QPointF(b.x.begin, y_.end), QPointF(b.x.end, y_.end)};
    }
    b.series->lowerSeries()->replace(lo);
    b.series->upperSeries()->replace(hi);
  }
}

Interval value_range(const std::vector<const Curve*>& curves, double margin) {
  double lo = INFINITY, hi = -INFINITY;
  for (const Curve* c : curves)
    for (double v : c->y)
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  if (!(lo <= hi)) return {};
  if (hi == lo) {
    const double s = lo == 0 ? 1.0 : 0.1 * std::fabs(lo);
    return {lo - s, hi + s};
  }
  return {lo - margin * (hi - lo), hi + margin * (hi - lo)};
}

}  // namespace erfinv_stage
