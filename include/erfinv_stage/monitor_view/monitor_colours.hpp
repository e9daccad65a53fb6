// The Capture Monitor's colours: the curves take the colours of the paths and markers in
// config/erfinv_stage.rviz (planned path green, executed path cyan, measured path pink, exposure
// window magenta), so the panel and the 3-D view read alike. test/checks/rviz_monitor.sh counts
// these colours inside the panel, which it finds by the plots' background.
#pragma once

#include <QColor>

namespace erfinv_stage {
namespace monitor_colours {

inline QColor planned() { return QColor(0, 255, 0); }
inline QColor executed() { return QColor(0, 255, 255); }
inline QColor measured() { return QColor(255, 128, 192); }
inline QColor exposure() { return QColor(255, 0, 255); }
// The executed edges' lateness: a blue of its own, so that the check tells the executed
// trajectory's curves (cyan) from the lateness points.
inline QColor lateness() { return QColor(0, 150, 255); }
inline QColor abort_bound() { return QColor(255, 170, 0); }
inline QColor background() { return QColor(24, 26, 33); }  // #181a21, the plots' background
inline QColor text() { return QColor(215, 215, 220); }
inline QColor grid() { return QColor(60, 62, 72); }

}  // namespace monitor_colours
}  // namespace erfinv_stage
