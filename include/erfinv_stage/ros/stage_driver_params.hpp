// The stage driver's parameters (config/stage.yaml + config/mock_stage.yaml or
// config/str4_stage.yaml, all in the driver's private namespace), read into the core types.
// Every parameter has a default and is checked (InvalidArgument names the resolved key, the
// value and the bound), see params.hpp.
#pragma once

#include <ros/node_handle.h>

#include <array>
#include <memory>
#include <string>

#include "erfinv_stage/ros/params.hpp"
#include "erfinv_stage/ros/stage_safety.hpp"
#include "erfinv_stage/timing/executed_psf.hpp"
#include "erfinv_stage/timing/gpiod_drive.hpp"
#include "erfinv_stage/timing/hal_servo_executor.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"
#include "erfinv_stage/timing/stage_job.hpp"
#include "erfinv_stage/timing/step_executor.hpp"

namespace erfinv_stage {

struct StageDriverParams {
  StageConfig stage;               // limits, axis direction, frames
  std::string backend = "mock";    // mock | gpiod | hal
  StageSetup setup;                // what jobs are checked against (limits = stage.limits)
  ExecutorConfig executor;
  StageDriverConfig driver;        // lead time, progress period, position known, heartbeat
  EStopConfig estop;               // the optional e-stop input line
  MockDriveConfig mock;            // backend mock
  GpiodDriveConfig gpiod;          // backend gpiod
  HalServoConfig hal;              // backend hal (hal/*)
  double hal_connect_timeout = 15;  // s: wait this long for HAL at start-up
  double spin_us = 0;              // busy-wait before each deadline
  double home_position = 0;        // mm: count 0 of the step grid
  bool enable_on_start = true;
  double joint_state_rate = 50;    // Hz
  std::string joint_name = "carriage";
  double executed_sample_dt = 0.001;     // s
  double truth_sample_dt = 0.001;        // s: the mock's ~ground_truth and its slices
  double early_exposure_margin = 0.01;   // s past the exposure end: ~exposure, ~psf mid-move
  double early_motion_margin = 0.06;     // s past the exposure end: ~exposed_executed
  double truth_slice_period = 0.005;     // s between ~ground_truth_slice messages (mock)
  double feedback_period = 0.05;         // s between the action's feedback messages
  int lateness_max_points = 2000;        // points of ~lateness per capture (decimated beyond)
  PsfGeometry psf{8.0, 180.0, 0.05};     // the executed PSF (psf/*: the planner's geometry)
  std::array<double, 3> camera_xyz{{0, 0, 0.05}};  // m, carriage -> camera
  std::array<double, 3> camera_rpy{{0, 0, 0}};     // rad
};

StageDriverParams load_stage_driver_params(const ros::NodeHandle& pnh);

// The mock's injected faults (mock/*). The driver reads them again at every capture goal, so a
// test or a lab demo can change them with rosparam between captures.
MockFaults load_mock_faults(const ros::NodeHandle& pnh);

// The edge backend the parameters name (MockDrive or GpiodDrive; throws BackendError when the
// GPIO lines cannot be opened). Null for backend hal: it is a HalServoExecutor (params.hal).
std::unique_ptr<DriveBackend> make_drive_backend(const StageDriverParams& params);

}  // namespace erfinv_stage
