#include "erfinv_stage/ros/image_conversions.hpp"

#include <cv_bridge/cv_bridge.h>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/image_encodings.h>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/image_io.hpp"

namespace erfinv_stage {
namespace {

namespace enc = sensor_msgs::image_encodings;

// Digital numbers at full scale (core/image_io.hpp); throws for the depths the core does not take.
double checked_full_scale(int depth, const std::string& encoding) {
  const double dn = full_scale(depth);
  if (dn == 0)
    throw InvalidArgument("image encoding", "'" + encoding + "'",
                          "must be 8/16-bit unsigned or float (OpenCV depth " +
                              std::to_string(depth) + ")");
  return dn;
}

// The OpenCV type of an encoding; throws InvalidArgument for one cv_bridge does not know.
int cv_type_of(const std::string& encoding) {
  try {
    return cv_bridge::getCvType(encoding);
  } catch (const std::exception& e) {
    throw InvalidArgument("image encoding", "'" + encoding + "'",
                          std::string("must be a sensor_msgs encoding (") + e.what() + ")");
  }
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

cv::Mat image_to_float(const sensor_msgs::Image& msg) {
  if (msg.width == 0 || msg.height == 0)
    throw InvalidArgument("image pixels", 0.0, "the image is empty (encoding '" + msg.encoding + "')");
  const int type = cv_type_of(msg.encoding);
  const std::size_t row = static_cast<std::size_t>(msg.width) * CV_ELEM_SIZE(type);
  if (msg.step < row)
    throw InvalidArgument("image step", msg.step,
                          "must be >= width x pixel size = " + std::to_string(row) + " bytes");
  if (msg.data.size() < static_cast<std::size_t>(msg.step) * msg.height)
    throw InvalidArgument("image data size", static_cast<double>(msg.data.size()),
                          "must be >= step x height = " +
                              std::to_string(static_cast<std::size_t>(msg.step) * msg.height) +
                              " bytes");
  // Shared, not copied: convertTo below makes the only copy before `msg` can go away.
  const cv_bridge::CvImageConstPtr cv = cv_bridge::toCvShare(msg, nullptr);
  const double scale = checked_full_scale(cv->image.depth(), msg.encoding);
  cv::Mat out;
  cv->image.convertTo(out, CV_32F, 1.0 / scale);
  return out;
}

cv::Mat image_to_float_mono(const sensor_msgs::Image& msg) {
  cv::Mat image = image_to_float(msg);
  const bool rgb = starts_with(msg.encoding, "rgb");
  switch (image.channels()) {
    case 1: return image;
    case 3: cv::cvtColor(image, image, rgb ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY); return image;
    case 4: cv::cvtColor(image, image, rgb ? cv::COLOR_RGBA2GRAY : cv::COLOR_BGRA2GRAY); return image;
    default:
      throw InvalidArgument("image channels", image.channels(),
                            "must be 1, 3 or 4 to give a grey image (encoding '" + msg.encoding + "')");
  }
}

sensor_msgs::ImagePtr float_to_image(const cv::Mat& image, const std_msgs::Header& header,
                                     const std::string& encoding) {
  const int type = cv_type_of(encoding);
  if (CV_MAT_CN(type) != image.channels())
    throw InvalidArgument("image channels", image.channels(),
                          "must be " + std::to_string(CV_MAT_CN(type)) + " for encoding '" +
                              encoding + "'");
  const double scale = checked_full_scale(CV_MAT_DEPTH(type), encoding);
  cv::Mat out;
  if (image.depth() == CV_MAT_DEPTH(type) && scale == 1.0)
    out = image;
  else
    image.convertTo(out, CV_MAT_DEPTH(type), scale);  // saturates to the integer range
  return cv_bridge::CvImage(header, encoding, out).toImageMsg();
}

std::string float_encoding(int channels) {
  if (channels == 1) return enc::TYPE_32FC1;
  if (channels == 3) return enc::TYPE_32FC3;
  return "32FC" + std::to_string(channels);
}

sensor_msgs::CameraInfo to_camera_info(const CameraModel& cam) {
  sensor_msgs::CameraInfo info;
  info.width = cam.sensor_width;
  info.height = cam.sensor_height;
  info.distortion_model = "plumb_bob";
  info.D.assign(5, 0.0);
  const double fx = cam.focal_length_px, fy = cam.fy();
  const cv::Point2d c = cam.principal_point();
  info.K = {fx, 0, c.x, 0, fy, c.y, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {fx, 0, c.x, 0, 0, fy, c.y, 0, 0, 0, 1, 0};
  if (!cam.roi.empty()) {
    const cv::Rect roi = cam.effective_roi();
    info.roi.x_offset = roi.x;
    info.roi.y_offset = roi.y;
    info.roi.width = roi.width;
    info.roi.height = roi.height;
  }
  return info;
}

}  // namespace erfinv_stage
