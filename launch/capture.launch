<!-- The lab PC: the STR4 drive on GPIO (libgpiod), a real camera driven by the trigger line.
       roslaunch erfinv_stage capture.launch image:=/xi/image_raw trigger_mode:=width [rviz:=true]
     Start the camera driver yourself (hardware-triggered; exposure by trigger width or by the
     camera), and remap its image topic here. Check config/str4_stage.yaml (GPIO chip, line
     offsets, steps_per_mm) against your wiring before the first move.
     A witness camera (or the capture camera in a rehearsal pass) may feed motion estimation
     through stream:=...; without one, captures restore with the expected PSF (refine_psf false). -->
<launch>
  <arg name="image" default="/camera/image_raw" doc="the camera driver's long-exposure image"/>
  <arg name="camera_info" default="/camera/camera_info"/>
  <arg name="stream" default="/stream/image_raw" doc="short-exposure frames for motion estimation"/>
  <arg name="trigger_mode" default="width" doc="width: exposure = trigger pulse; edge: camera sets it"/>
  <arg name="stage_config" default="$(find erfinv_stage)/config/stage.yaml"/>
  <arg name="drive_config" default="$(find erfinv_stage)/config/str4_stage.yaml"/>
  <arg name="motion_angle_deg" default="0.0"
       doc="direction the scene moves in the image when the carriage moves +x (PSF angle)"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find erfinv_stage)/config/erfinv_stage.rviz"/>
  <arg name="record" default="false"/>
  <arg name="manager" default="erfinv_manager"/>
  <arg name="stage_manager" default="stage_manager"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"
        required="true">
    <param name="num_worker_threads" value="8"/>
  </node>
  <!-- The stage driver in a process of its own: its step thread shares no memory-map lock with
       the image nodelets, and it locks and pre-faults its memory at start-up. -->
  <node pkg="nodelet" type="nodelet" name="$(arg stage_manager)" args="manager" output="screen"
        required="true">
    <param name="num_worker_threads" value="4"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="planner" output="screen" required="true"
        args="load erfinv_stage/PlannerNodelet $(arg manager)">
    <rosparam file="$(arg stage_config)" command="load"/>
    <rosparam file="$(find erfinv_stage)/config/planner.yaml" command="load"/>
    <param name="angle_deg" value="$(arg motion_angle_deg)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="stage_driver" output="screen" required="true"
        args="load erfinv_stage/StageDriverNodelet $(arg stage_manager)">
    <rosparam file="$(arg stage_config)" command="load"/>
    <rosparam file="$(arg drive_config)" command="load"/>
    <param name="backend" value="gpiod"/>
    <param name="trigger_mode" value="$(arg trigger_mode)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="motion_estimator" output="screen"
        args="load erfinv_stage/MotionEstimatorNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/motion_estimator.yaml" command="load"/>
    <param name="motion_angle_deg" value="$(arg motion_angle_deg)"/>
    <remap from="stream/image_raw" to="$(arg stream)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="coordinator" output="screen" required="true"
        args="load erfinv_stage/CaptureCoordinatorNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/coordinator.yaml" command="load"/>
    <remap from="camera/image_raw" to="$(arg image)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(arg rviz_config)"/>

  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-o erfinv_capture /planner/trajectory /planner/psf /stage_driver/commanded
              /stage_driver/exposure /stage_driver/executed /joint_states /tf /tf_static
              $(arg image) $(arg camera_info) /motion_estimator/psf /motion_estimator/measured
              /coordinator/restored /coordinator/report"/>
</launch>
