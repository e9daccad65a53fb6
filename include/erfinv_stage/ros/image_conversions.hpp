// sensor_msgs/Image <-> the core's float images on [0, 1]: the one place that knows how an
// encoding's digital numbers map to intensities; and a camera model's sensor_msgs/CameraInfo. 8-bit: DN / 255, 16-bit: DN / 65535 (a 12-bit
// camera spreads its levels over the 16-bit range, as mono16 asks), float: as it is.
// Every nodelet that turns an image into pixels for the core, or back, calls these.
#pragma once

#include <opencv2/core.hpp>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <string>

#include "erfinv_stage/imaging/camera_model.hpp"

namespace erfinv_stage {

// CV_32F with the image's channels (in the encoding's order). Throws InvalidArgument for an
// empty image or a depth other than 8U, 16U, 32F or 64F (naming the encoding).
cv::Mat image_to_float(const sensor_msgs::Image& msg);
// The same as one grey channel: colour encodings (rgb/bgr, with alpha) are converted to grey;
// throws InvalidArgument for any other channel count.
cv::Mat image_to_float_mono(const sensor_msgs::Image& msg);

// `image` on [0, 1] (CV_32F or CV_64F) as a message of `encoding`: 8/16-bit unsigned scaled by
// 255 / 65535 (saturating at the range), 32F/64F as they are. Throws InvalidArgument when the
// channel counts differ or the encoding's depth is not one of those.
sensor_msgs::ImagePtr float_to_image(const cv::Mat& image, const std_msgs::Header& header,
                                     const std::string& encoding);
// 32FC1 or 32FC3 (or 32FC<n>) for an image of `channels` channels.
std::string float_encoding(int channels);

// The camera's fixed camera info (header left to the caller): full-sensor size and pinhole
// intrinsics (fx, fy, principal point; no distortion: plumb_bob with D = 0), the ROI in roi
// when one is set (REP 104). The one conversion for the capture and the tracking camera.
sensor_msgs::CameraInfo to_camera_info(const CameraModel& camera);

}  // namespace erfinv_stage
