<library path="lib/liberfinv_stage_nodelets">
  <class name="erfinv_stage/PlannerNodelet" type="erfinv_stage::PlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>Plans captures (service ~plan); publishes the path and rviz markers.</description>
  </class>
  <class name="erfinv_stage/StageDriverNodelet" type="erfinv_stage::StageDriverNodelet" base_class_type="nodelet::Nodelet">
    <description>Executes plans on a drive backend (mock or gpiod) with hard timing and fires the camera trigger.</description>
  </class>
  <class name="erfinv_stage/MockCameraNodelet" type="erfinv_stage::MockCameraNodelet" base_class_type="nodelet::Nodelet">
    <description>Renders the long exposure and the short-exposure frame stream a camera on the stage would see.</description>
  </class>
  <class name="erfinv_stage/MotionEstimatorNodelet" type="erfinv_stage::MotionEstimatorNodelet" base_class_type="nodelet::Nodelet">
    <description>Tracks the frame stream with ViSP and publishes the measured trajectory and refined PSF.</description>
  </class>
  <class name="erfinv_stage/DeblurNodelet" type="erfinv_stage::DeblurNodelet" base_class_type="nodelet::Nodelet">
    <description>Richardson-Lucy deconvolution of the exposure with the refined or expected PSF.</description>
  </class>
  <class name="erfinv_stage/CaptureCoordinatorNodelet" type="erfinv_stage::CaptureCoordinatorNodelet" base_class_type="nodelet::Nodelet">
    <description>Runs one capture per action goal: plan, execute, image, refine PSF, deblur, report.</description>
  </class>
  <class name="erfinv_stage/AravisCameraNodelet" type="erfinv_stage::AravisCameraNodelet" base_class_type="nodelet::Nodelet">
    <description>A GenICam camera (GigE Vision, USB3 Vision) through Aravis, triggered by the stage driver; stamps frames with the driver's exposure events.</description>
  </class>
</library>
