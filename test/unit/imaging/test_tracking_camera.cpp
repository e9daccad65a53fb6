// TrackingRenderer: the second camera's frames at its own geometry. A bright dot on the scene
// appears where its intrinsics and mount put it, moves at its own px/mm and in its own image
// direction when the carriage moves, and a footprint off the scene is refused naming the camera.
#include "erfinv_stage/imaging/tracking_camera.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

constexpr double kSceneCentreX = 60.0;  // mm: the capture camera's principal point sees c_scene

CameraModel capture_camera() {  // 8 px/mm, 180 deg
  CameraModel c;
  c.sensor_width = 96;
  c.sensor_height = 64;
  return c;
}

TrackingCamera tracking_camera() {  // 12 px/mm, 80 x 60, offset 2 mm along, 1 mm across
  TrackingCamera t;
  t.camera.focal_length_px = 2160;
  t.camera.working_distance_mm = 180;
  t.camera.sensor_width = 80;
  t.camera.sensor_height = 60;
  t.offset_along_mm = 2.0;
  t.offset_across_mm = 1.0;
  return t;
}

// A dark scene with one Gaussian dot (sigma 2 px) at `dot`.
cv::Mat dot_scene(cv::Point2d dot) {
  cv::Mat s(300, 400, CV_32FC1);
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c)
      s.at<float>(r, c) = 0.1f + 0.8f * std::exp(-((c - dot.x) * (c - dot.x) + (r - dot.y) * (r - dot.y)) / 8.0);
  return s;
}

cv::Point2d centroid(const cv::Mat& img) {
  cv::Mat above;
  cv::subtract(img, cv::Scalar(0.1), above);
  cv::threshold(above, above, 0, 0, cv::THRESH_TOZERO);
  const cv::Moments m = cv::moments(above);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

const cv::Point2d kSceneCentre(199.5, 149.5);

TEST(TrackingRenderer, ItsPrincipalPointLooksAtTheMountOffset) {
  const TrackingRenderer r(dot_scene(kSceneCentre), capture_camera(), tracking_camera(), kSceneCentreX);
  // u = (-1, 0), w = (0, -1): 2 mm along and 1 mm across at 8 px/mm -> +16 columns, +8 rows.
  const cv::Point2d p = r.tracking().camera.principal_point();
  const cv::Point2d q = r.scene_point(p, kSceneCentreX);
  EXPECT_NEAR(q.x, kSceneCentre.x + 16, 1e-9);
  EXPECT_NEAR(q.y, kSceneCentre.y + 8, 1e-9);
  // One tracking pixel is 8 / 12 scene px.
  const cv::Point2d q1 = r.scene_point(p + cv::Point2d(3, 0), kSceneCentreX);
  EXPECT_NEAR(q1.x - q.x, 2.0, 1e-9);
}

TEST(TrackingRenderer, ADotAppearsWhereTheGeometrySaysAndMovesAtItsOwnScale) {
  // The dot 6 scene px right and 4 below what the principal point sees: 9 and 6 tracking px.
  const cv::Point2d seen = kSceneCentre + cv::Point2d(16, 8);
  const TrackingRenderer r(dot_scene(seen + cv::Point2d(6, 4)), capture_camera(), tracking_camera(), kSceneCentreX);
  const cv::Point2d p = r.tracking().camera.principal_point();
  const cv::Mat v = r.view(kSceneCentreX);
  ASSERT_EQ(v.cols, 80);
  ASSERT_EQ(v.rows, 60);
  const cv::Point2d c0 = centroid(v);
  EXPECT_NEAR(c0.x, p.x + 9, 0.05);
  EXPECT_NEAR(c0.y, p.y + 6, 0.05);
  // The carriage +1 mm: the content moves 12 px (its scale, not the capture camera's 8) to -columns.
  const cv::Point2d c1 = centroid(r.view(kSceneCentreX + 1.0));
  EXPECT_NEAR(c1.x - c0.x, -12.0, 0.05);
  EXPECT_NEAR(c1.y - c0.y, 0.0, 0.05);
}

TEST(TrackingRenderer, ARotatedCameraSeesTheMotionInItsOwnDirection) {
  TrackingCamera t = tracking_camera();
  t.camera.motion_angle_deg = 90;  // rotated: the content moves +rows per +x
  t.offset_along_mm = t.offset_across_mm = 0;
  const TrackingRenderer r(dot_scene(kSceneCentre), capture_camera(), t, kSceneCentreX);
  const cv::Point2d c0 = centroid(r.view(kSceneCentreX)), c1 = centroid(r.view(kSceneCentreX + 1.0));
  EXPECT_NEAR(c1.x - c0.x, 0.0, 0.05);
  EXPECT_NEAR(c1.y - c0.y, 12.0, 0.05);
  // Non-square pixels: fy = fx / 2 makes the same mm 6 rows.
  t.camera.focal_length_y_px = 1080;
  const TrackingRenderer half(dot_scene(kSceneCentre), capture_camera(), t, kSceneCentreX);
  const cv::Point2d h0 = centroid(half.view(kSceneCentreX)), h1 = centroid(half.view(kSceneCentreX + 1.0));
  EXPECT_NEAR(h1.y - h0.y, 6.0, 0.05);
}

TEST(TrackingRenderer, AFootprintOffTheSceneIsRefusedNamingTheTrackingCamera) {
  TrackingCamera t = tracking_camera();
  t.offset_along_mm = 30;  // 240 scene px: beyond the 400 px scene's edge
  const TrackingRenderer r(dot_scene(kSceneCentre), capture_camera(), t, kSceneCentreX);
  try {
    r.check_in_scene(kSceneCentreX, kSceneCentreX);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("tracking camera"), std::string::npos) << e.what();
  }
  t.camera.focal_length_px = -1;
  EXPECT_THROW((void)TrackingRenderer(dot_scene(kSceneCentre), capture_camera(), t, kSceneCentreX), InvalidArgument);
}

}  // namespace
}  // namespace erfinv_stage
