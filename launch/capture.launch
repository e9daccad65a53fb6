<!-- The lab PC: the STR4 drive on GPIO (libgpiod) or through LinuxCNC HAL (backend:=hal), a
     real camera driven by the trigger line.
       roslaunch erfinv_stage capture.launch camera_id:=<Aravis id, IP or serial> [rviz:=true]
         (camera:=aravis, the default: a GigE Vision / USB3 Vision camera through Aravis, in the
          manager, configured by camera_config; its exposure mode follows trigger_mode)
       roslaunch erfinv_stage capture.launch camera:=external image:=/xi/image_raw trigger_mode:=width
         (another driver, started by you, hardware-triggered; its image topic remapped here)
       roslaunch erfinv_stage capture.launch backend:=hal hal_config:=mesa_7i96s camera_id:=...
     Check config/str4_stage.yaml (GPIO chip, line offsets, steps_per_mm) and
     config/aravis_camera.yaml (trigger line, activation) against your wiring before the first move.
     Every capture restores with the stage driver's executed PSF (the motion it played, from the
     actual edge times). Motion estimation can refine it, with frames from:
       a second camera on the carriage (stream:=its image topic; free-running during the move;
         its calibration and mount in config/tracking_camera.yaml, tracking_camera_config:=), or
       the capture camera itself in trigger-width mode (pre_frames:=8 post_frames:=8: the driver
       adds short trigger pulses around the exposure pulse; stream:= the camera's image topic, the
       camera's shortest frame period in camera_min_frame_period), or
       none (refine_psf false): the executed PSF is used. -->
<launch>
  <arg name="camera" default="aravis" doc="aravis: the Aravis camera nodelet; external: another driver"/>
  <arg name="camera_id" default="" doc="aravis: device id, IP address or serial ('': the first camera)"/>
  <arg name="camera_config" default="$(find erfinv_stage)/config/aravis_camera.yaml"/>
  <arg name="image" default="/camera/image_raw" doc="external: the driver's long-exposure image"/>
  <arg name="camera_info" default="/camera/camera_info"/>
  <arg name="stream" default="/tracking_camera/image_raw"
       doc="short-exposure frames for motion estimation: the tracking camera's, or (pulse train) the capture camera's"/>
  <arg name="tracking_camera_config" default="$(find erfinv_stage)/config/tracking_camera.yaml"
       doc="the tracking camera's intrinsics (its calibration) and mount, when pre_frames is 0"/>
  <arg name="trigger_mode" default="width" doc="width: exposure = trigger pulse; edge: camera sets it"/>
  <arg name="stage_config" default="$(find erfinv_stage)/config/stage.yaml"/>
  <arg name="drive_config" default="$(find erfinv_stage)/config/str4_stage.yaml"/>
  <arg name="backend" default="gpiod" doc="gpiod: soft timing (user-space edges); hal: LinuxCNC HAL, hard timing"/>
  <arg name="hal_config" default="mesa_7i96s" doc="backend hal: sim | mesa_7i96s | parport | a path to a .hal file"/>
  <arg name="hal_file" value="$(eval hal_config if '/' in hal_config else find('erfinv_stage') + '/config/hal/' + hal_config + '.hal')"/>
  <arg name="hal_sim" value="$(eval backend == 'hal' and hal_config == 'sim')"/>
  <arg name="hal_session" default="$(anon capture_hal)" doc="backend hal: tags this launch's HAL session: the driver attaches to it only"/>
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
  <arg name="stage_manager" default="stage_manager"/>
  <!-- as in mock_capture.launch: one malloc arena, so the image manager keeps one heap peak -->
  <arg name="image_arena_max" default="1" doc="MALLOC_ARENA_MAX of the image manager (0: glibc's default, 8 per core)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"
        required="true">
    <env if="$(eval int(image_arena_max) > 0)" name="MALLOC_ARENA_MAX" value="$(arg image_arena_max)"/>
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
    <param name="px_per_mm" value="$(arg px_per_mm)"/>
  </node>

  <!-- backend hal: HAL first (scripts/erfinv_hal: RTAPI_UID as root, halrun -U on exit); the
       driver waits for it (hal/connect_timeout). -->
  <node if="$(eval backend == 'hal')" pkg="erfinv_stage" type="erfinv_hal" name="hal"
        args="--session=$(arg hal_session) $(arg hal_file)" output="screen" required="true"/>

  <node pkg="nodelet" type="nodelet" name="stage_driver" output="screen" required="true"
        args="load erfinv_stage/StageDriverNodelet $(arg stage_manager)">
    <rosparam file="$(arg stage_config)" command="load"/>
    <rosparam file="$(arg drive_config)" command="load"/>
    <rosparam if="$(eval backend == 'hal')" file="$(find erfinv_stage)/config/hal_stage.yaml" command="load"/>
    <rosparam if="$(arg hal_sim)" file="$(find erfinv_stage)/config/hal/sim_drive.yaml" command="load"/>
    <param if="$(arg hal_sim)" name="hal/lead_time" value="0.2"/>
    <param if="$(eval hal_config == 'mesa_7i96s')" name="hal/stepgen" value="hm2_7i96s.0.stepgen.00"/>
    <param if="$(eval backend == 'hal')" name="hal/session" value="$(arg hal_session)"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="trigger_mode" value="$(arg trigger_mode)"/>
    <param name="psf/px_per_mm" value="$(arg px_per_mm)"/>
    <param name="psf/angle_deg" value="$(arg motion_angle_deg)"/>
    <param name="trigger/pre_frames" value="$(arg pre_frames)"/>
    <param name="trigger/post_frames" value="$(arg post_frames)"/>
    <param name="trigger/frame_period" value="$(arg frame_period)"/>
    <param name="trigger/frame_width" value="$(arg frame_width)"/>
    <param name="trigger/camera_min_frame_period" value="$(arg camera_min_frame_period)"/>
  </node>

  <node if="$(eval camera == 'aravis')" pkg="nodelet" type="nodelet" name="aravis_camera" output="screen"
        required="true" args="load erfinv_stage/AravisCameraNodelet $(arg manager)">
    <rosparam file="$(arg camera_config)" command="load"/>
    <param name="camera_id" value="$(arg camera_id)"/>
    <!-- the driver's pulse is the exposure (width), or its edge starts a timed one (edge) -->
    <param name="exposure_mode" value="$(eval 'TriggerWidth' if trigger_mode == 'width' else 'Timed')"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="motion_estimator" output="screen"
        args="load erfinv_stage/MotionEstimatorNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/motion_estimator.yaml" command="load"/>
    <rosparam file="$(arg tracking_camera_config)" command="load" ns="tracking_camera"/>
    <param name="motion_angle_deg" value="$(arg motion_angle_deg)"/>
    <param name="px_per_mm" value="$(arg px_per_mm)"/>
    <param name="stream_mode" value="$(eval 'pulse_train' if int(pre_frames) + int(post_frames) > 0 else 'second_camera')"/>
    <remap from="stream/image_raw" to="$(arg stream)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="coordinator" output="screen" required="true"
        args="load erfinv_stage/CaptureCoordinatorNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/coordinator.yaml" command="load"/>
    <remap if="$(eval camera == 'external')" from="camera/image_raw" to="$(arg image)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(arg rviz_config)"/>

  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-o erfinv_capture /planner/trajectory /planner/psf /stage_driver/commanded
              /stage_driver/exposure /stage_driver/executed /stage_driver/psf /joint_states /tf /tf_static
              $(arg image) $(arg camera_info) /camera/status /motion_estimator/psf /motion_estimator/measured
              /coordinator/restored /coordinator/report"/>
</launch>
