<!-- The lab PC: the STR4 drive on GPIO (libgpiod), a real camera driven by the trigger line.
       roslaunch erfinv_stage capture.launch image:=/xi/image_raw trigger_mode:=width [rviz:=true]
     Start the camera driver yourself (hardware-triggered; exposure by trigger width or by the
     camera), and remap its image topic here. Check config/str4_stage.yaml (GPIO chip, line
     offsets, steps_per_mm) against your wiring before the first move.
     Every capture restores with the stage driver's executed PSF (the motion it played, from the
     actual edge times). Motion estimation can refine it, with frames from:
       a second camera on the carriage (stream:=its image topic; free-running during the move), or
       the capture camera itself in trigger-width mode (pre_frames:=8 post_frames:=8: the driver
       adds short trigger pulses around the exposure pulse; stream:= the camera's image topic, the
       camera's shortest frame period in camera_min_frame_period), or
       none (refine_psf false): the executed PSF is used. -->
<launch>
  <arg name="image" default="/camera/image_raw" doc="the camera driver's long-exposure image"/>
  <arg name="camera_info" default="/camera/camera_info"/>
  <arg name="stream" default="/stream/image_raw" doc="short-exposure frames for motion estimation"/>
  <arg name="trigger_mode" default="width" doc="width: exposure = trigger pulse; edge: camera sets it"/>
  <arg name="stage_config" default="$(find erfinv_stage)/config/stage.yaml"/>
  <arg name="drive_config" default="$(find erfinv_stage)/config/str4_stage.yaml"/>
  <arg name="motion_angle_deg" default="0.0"
       doc="direction the scene moves in the image when the carriage moves +x (PSF angle)"/>
  <arg name="px_per_mm" default="8.0" doc="camera magnification (planner and executed PSF)"/>
  <arg name="pre_frames" default="0" doc="pulse_train: frame pulses before the exposure (0: no pulse train)"/>
  <arg name="post_frames" default="0" doc="pulse_train: frame pulses after the exposure"/>
  <arg name="frame_period" default="0.01" doc="pulse_train: s between frame pulses"/>
  <arg name="frame_width" default="0.001" doc="pulse_train: s, each frame's exposure"/>
  <arg name="camera_min_frame_period" default="0.002" doc="the camera's shortest frame period, s"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find erfinv_stage)/config/erfinv_stage.rviz"/>
  <arg name="record" default="false"/>
  <arg name="manager" default="erfinv_manager"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"
        required="true">
    <param name="num_worker_threads" value="8"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="planner" output="screen" required="true"
        args="load erfinv_stage/PlannerNodelet $(arg manager)">
    <rosparam file="$(arg stage_config)" command="load"/>
    <rosparam file="$(find erfinv_stage)/config/planner.yaml" command="load"/>
    <param name="angle_deg" value="$(arg motion_angle_deg)"/>
    <param name="px_per_mm" value="$(arg px_per_mm)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="stage_driver" output="screen" required="true"
        args="load erfinv_stage/StageDriverNodelet $(arg manager)">
    <rosparam file="$(arg stage_config)" command="load"/>
    <rosparam file="$(arg drive_config)" command="load"/>
    <param name="backend" value="gpiod"/>
    <param name="trigger_mode" value="$(arg trigger_mode)"/>
    <param name="psf/px_per_mm" value="$(arg px_per_mm)"/>
    <param name="psf/angle_deg" value="$(arg motion_angle_deg)"/>
    <param name="trigger/pre_frames" value="$(arg pre_frames)"/>
    <param name="trigger/post_frames" value="$(arg post_frames)"/>
    <param name="trigger/frame_period" value="$(arg frame_period)"/>
    <param name="trigger/frame_width" value="$(arg frame_width)"/>
    <param name="trigger/camera_min_frame_period" value="$(arg camera_min_frame_period)"/>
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
              /stage_driver/exposure /stage_driver/executed /stage_driver/psf /joint_states /tf /tf_static
              $(arg image) $(arg camera_info) /motion_estimator/psf /motion_estimator/measured
              /coordinator/restored /coordinator/report"/>
</launch>
