<!-- The whole stack on the mock stage and the mock camera: the stage driver in a nodelet
     manager of its own (its step thread must not share a process, and so a memory-map lock and
     page faults, with the renderer's image buffers), every other nodelet in a second one.
       roslaunch erfinv_stage mock_capture.launch [rviz:=true] [record:=true]
         [profile:=erfinv] [entry_speed:=50] [gamma:=3]
         [fault_lag:=0.02] [fault_scale_error:=0.02] [fault_torque_accel_limit:=0] ...
         [sensor_width:=320 sensor_height:=240 scene_scale:=0.25] [refine:=false]
     Then ask for a capture:  rosrun erfinv_stage erfinv_capture  (install space; in the devel
     space build/devel/lib/erfinv_stage/erfinv_capture), or use the action /coordinator/capture.
     Parameters: config/*.yaml, overridden below by the arguments. -->
<launch>
  <arg name="profile" default="erfinv" doc="the planner's default profile"/>
  <arg name="entry_speed" default="50.0" doc="v_e, mm/s"/>
  <arg name="gamma" default="3.0" doc="window half-length, mm"/>
  <arg name="motion_angle_deg" default="180.0"
       doc="scene motion direction in the image (mock camera), and so the angle of every PSF"/>
  <arg name="refine" default="true" doc="run the motion estimator (refined PSFs)"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find erfinv_stage)/config/erfinv_stage.rviz"/>
  <arg name="rviz_respawn" default="false" doc="restart rviz if it dies (the headless checks)"/>
  <arg name="record" default="false" doc="rosbag the capture topics into ROS_HOME"/>
  <arg name="bag_prefix" default="erfinv_capture"/>
  <arg name="live_deblur" default="false" doc="also run the deblur nodelet on every exposure"/>
  <!-- mock-stage faults (config/mock_stage.yaml, mock:) -->
  <arg name="fault_lag" default="0.0" doc="constant actuation lag, s"/>
  <arg name="fault_scale_error" default="0.0" doc="steps_per_mm error, fraction (0.02 = 2 %)"/>
  <arg name="fault_trigger_latency" default="0.0" doc="trigger latency, s"/>
  <arg name="fault_torque_accel_limit" default="0.0" doc="missed steps above this accel, mm/s^2 (0: off)"/>
  <arg name="fault_stall_after_steps" default="-1" doc="stall after N steps (-1: off)"/>
  <!-- The stage driver's process is small (no image buffers), so it locks its memory at start-up
       (mlockall, then stack and heap pre-faulted): no page fault while stepping. -->
  <arg name="lock_memory" default="true" doc="mlockall the stage driver's process at start-up"/>
  <arg name="step_cpu" default="-1"
       doc="pin the step thread to this CPU (-1: do not pin); pair with other_cpus"/>
  <arg name="other_cpus" default=""
       doc="taskset CPU list for the other manager, e.g. 0 to keep the renderer off step_cpu 1 ('': any)"/>
  <arg name="fault_missed_steps" default="0" doc="steps lost in a row (0: off) ..."/>
  <arg name="fault_missed_steps_after" default="0" doc="... after this many steps"/>
  <!-- The faults are read again at every capture: rosparam set /stage_driver/mock/lag 0.02 -->
  <!-- Where the motion estimator's frames come from (mock camera ~stream_mode):
         second_camera  a tracking camera on the carriage streaming during the move (hardware:
                        a second camera, its own topic);
         pulse_train    the capture camera itself, trigger-width mode: the stage driver adds
                        pre_frames / post_frames short pulses around the exposure pulse (hardware:
                        one camera whose trigger-width mode takes pulses frame_period apart);
         none           no frames: the executed PSF is used. -->
  <arg name="stream_mode" default="second_camera" doc="second_camera | pulse_train | none"/>
  <arg name="tracking_camera_config" default="$(find erfinv_stage)/config/tracking_camera.yaml"
       doc="second_camera: the tracking camera's intrinsics and mount (mock camera and estimator)"/>
  <arg name="pre_frames" default="6" doc="pulse_train: frame pulses before the exposure"/>
  <arg name="post_frames" default="6" doc="pulse_train: frame pulses after the exposure"/>
  <arg name="frame_period" default="0.005" doc="pulse_train: s between frame pulses"/>
  <arg name="frame_width" default="0.001" doc="pulse_train: s, each frame's exposure"/>
  <arg name="max_psf_l1" default="0.05" doc="stage driver: flag a capture whose executed PSF is this far from the plan's (L1)"/>
  <arg name="abort_lateness_us" default="" doc="override config/mock_stage.yaml's abort bound, us (0: never)"/>
  <!-- mock camera: a smaller sensor makes every phase faster -->
  <arg name="sensor_width" default="1936"/>
  <arg name="sensor_height" default="1216"/>
  <arg name="scene_scale" default="1.0"/>
  <arg name="stream_rate" default="200.0"/>
  <arg name="image_timeout" default="60.0" doc="coordinator: exposure / refined PSF within this after the move, s"/>
  <arg name="manager" default="erfinv_manager"/>
  <!-- glibc malloc arenas of the image manager: with the heap retention of the image nodelets
       (core/heap_retention.hpp) each arena keeps its own peak resident, so with glibc's default
       (8 per core) the manager's RSS ratchets up capture after capture; one arena keeps one peak.
       0: glibc's default. -->
  <arg name="image_arena_max" default="1" doc="MALLOC_ARENA_MAX of the image manager (0: glibc's default, 8 per core)"/>
  <arg name="stage_manager" default="stage_manager"/>
  <arg name="save_root" default="" doc="coordinator: a goal's save_dir must lie within this (empty: $ROS_HOME/erfinv_captures)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"
        required="true" launch-prefix="$(eval ('taskset -c ' + other_cpus) if other_cpus else '')">
    <env if="$(eval int(image_arena_max) > 0)" name="MALLOC_ARENA_MAX" value="$(arg image_arena_max)"/>
    <param name="num_worker_threads" value="8"/>
  </node>
  <!-- the stage driver's own process: its services and action need few worker threads -->
  <node pkg="nodelet" type="nodelet" name="$(arg stage_manager)" args="manager" output="screen"
        required="true">
    <param name="num_worker_threads" value="4"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="planner" output="screen" required="true"
        args="load erfinv_stage/PlannerNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/stage.yaml" command="load"/>
    <rosparam file="$(find erfinv_stage)/config/planner.yaml" command="load"/>
    <param name="profile" value="$(arg profile)"/>
    <param name="entry_speed" value="$(arg entry_speed)"/>
    <param name="gamma" value="$(arg gamma)"/>
    <!-- the expected PSF must point the way the camera sees the scene move -->
    <param name="angle_deg" value="$(arg motion_angle_deg)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="stage_driver" output="screen" required="true"
        args="load erfinv_stage/StageDriverNodelet $(arg stage_manager)">
    <rosparam file="$(find erfinv_stage)/config/stage.yaml" command="load"/>
    <rosparam file="$(find erfinv_stage)/config/mock_stage.yaml" command="load"/>
    <param name="backend" value="mock"/>
    <param name="lock_memory" value="$(arg lock_memory)"/>
    <param name="cpu_affinity" value="$(arg step_cpu)"/>
    <param name="prefault_heap_mb" value="32"/>
    <param if="$(eval abort_lateness_us != '')" name="abort_lateness_us" value="$(arg abort_lateness_us)"/>
    <param name="mock/lag" value="$(arg fault_lag)"/>
    <param name="mock/scale_error" value="$(arg fault_scale_error)"/>
    <param name="mock/trigger_latency" value="$(arg fault_trigger_latency)"/>
    <param name="mock/torque_accel_limit" value="$(arg fault_torque_accel_limit)"/>
    <param name="mock/stall_after_steps" value="$(arg fault_stall_after_steps)"/>
    <param name="mock/missed_steps" value="$(arg fault_missed_steps)"/>
    <param name="mock/missed_steps_after" value="$(arg fault_missed_steps_after)"/>
    <!-- the executed PSF on the planner's geometry -->
    <param name="psf/px_per_mm" value="8.0"/>
    <param name="psf/angle_deg" value="$(arg motion_angle_deg)"/>
    <param name="psf/max_l1" value="$(arg max_psf_l1)"/>
    <param if="$(eval stream_mode == 'pulse_train')" name="trigger/pre_frames" value="$(arg pre_frames)"/>
    <param if="$(eval stream_mode == 'pulse_train')" name="trigger/post_frames" value="$(arg post_frames)"/>
    <param name="trigger/frame_period" value="$(arg frame_period)"/>
    <param name="trigger/frame_width" value="$(arg frame_width)"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="mock_camera" output="screen" required="true"
        args="load erfinv_stage/MockCameraNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/mock_camera.yaml" command="load"/>
    <rosparam file="$(arg tracking_camera_config)" command="load" ns="tracking_camera"/>
    <param name="sensor_width" value="$(arg sensor_width)"/>
    <param name="sensor_height" value="$(arg sensor_height)"/>
    <param name="scene_scale" value="$(arg scene_scale)"/>
    <param name="stream_rate" value="$(arg stream_rate)"/>
    <param name="motion_angle_deg" value="$(arg motion_angle_deg)"/>
    <param name="stream_mode" value="$(arg stream_mode)"/>
    <!-- the camera sees the simulated carriage (and its trigger latency), not the driver's steps -->
    <remap from="stage_driver/executed" to="stage_driver/ground_truth"/>
    <!-- and its motion up to just past the exposure, mid-move: the exposure is rendered at once -->
    <remap from="stage_driver/exposed_motion" to="stage_driver/exposed_ground_truth"/>
    <remap from="stage_driver/motion_slice" to="stage_driver/ground_truth_slice"/>
  </node>

  <node if="$(arg refine)" pkg="nodelet" type="nodelet" name="motion_estimator" output="screen" required="true"
        args="load erfinv_stage/MotionEstimatorNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/motion_estimator.yaml" command="load"/>
    <rosparam file="$(arg tracking_camera_config)" command="load" ns="tracking_camera"/>
    <param name="motion_angle_deg" value="$(arg motion_angle_deg)"/>
    <param name="stream_mode" value="$(arg stream_mode)"/>
    <!-- second_camera: the tracking camera's own topic -->
    <remap if="$(eval stream_mode == 'second_camera')" from="stream/image_raw" to="tracking_camera/image_raw"/>
    <!-- pulse_train: no frame can lie inside the long exposure -->
    <param if="$(eval stream_mode == 'pulse_train')" name="min_frames_in_window" value="0"/>
    <param name="frames_share_trigger" value="$(eval stream_mode == 'pulse_train')"/>
    <!-- the content moves the whole window (~50 px) between the last pre and the first post
         frame: a smaller template stays inside the frame -->
    <param if="$(eval stream_mode == 'pulse_train')" name="template_width" value="96"/>
    <param if="$(eval stream_mode == 'pulse_train')" name="template_height" value="96"/>
  </node>

  <node pkg="nodelet" type="nodelet" name="coordinator" output="screen" required="true"
        args="load erfinv_stage/CaptureCoordinatorNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/coordinator.yaml" command="load"/>
    <!-- the mock camera renders the exposure mid-move, its 120 stream frames after the move: ~20 s
         for a 968 x 608 sensor on a loaded 2-core VM, so wait longer than for a real camera -->
    <param name="image_timeout" value="$(arg image_timeout)"/>
    <param name="psf_timeout" value="$(arg image_timeout)"/>
    <param if="$(eval save_root != '')" name="save_root" value="$(arg save_root)"/>
  </node>

  <node if="$(arg live_deblur)" pkg="nodelet" type="nodelet" name="deblur" output="screen"
        args="load erfinv_stage/DeblurNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/deblur.yaml" command="load"/>
    <remap from="psf" to="motion_estimator/psf"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(arg rviz_config)" respawn="$(arg rviz_respawn)" respawn_delay="1"/>

  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-o $(arg bag_prefix) /planner/trajectory /planner/psf /stage_driver/commanded
              /stage_driver/exposure /stage_driver/executed /stage_driver/ground_truth /stage_driver/exposed_ground_truth /stage_driver/psf /joint_states /tf /tf_static
              /camera/image_raw /camera/camera_info /camera/exposure /camera/latent
              /motion_estimator/psf /motion_estimator/measured /coordinator/restored
              /coordinator/report"/>
</launch>
