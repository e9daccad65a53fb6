// Every generated message, service and action header of the package, in one include.
// The message erfinv_stage/StageLimitsMsg is named so that it does not clash with the core's
// struct erfinv_stage::StageLimits (capture_planner.hpp) in the same namespace.
#pragma once

#include <erfinv_stage/AssertPosition.h>
#include <erfinv_stage/CaptureAction.h>
#include <erfinv_stage/CaptureReport.h>
#include <erfinv_stage/CaptureSpec.h>
#include <erfinv_stage/EdgeLateness.h>
#include <erfinv_stage/ExecuteTrajectoryAction.h>
#include <erfinv_stage/ExposureEvent.h>
#include <erfinv_stage/MoveTo.h>
#include <erfinv_stage/PSF.h>
#include <erfinv_stage/PlanCapture.h>
#include <erfinv_stage/StageLimitsMsg.h>
#include <erfinv_stage/StageTrajectory.h>
#include <erfinv_stage/TimingStats.h>
