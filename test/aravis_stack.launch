<!-- One capture stack for test/aravis_camera.test: planner, mock stage driver, coordinator and
     the Aravis camera (software trigger on the driver's exposure event), in the caller's
     namespace, loaded into an existing manager. -->
<launch>
  <arg name="manager"/>
  <arg name="camera_id"/>
  <arg name="width"/>
  <arg name="height"/>
  <arg name="camera_info_url" default=""/>

  <node pkg="nodelet" type="nodelet" name="planner" args="load erfinv_stage/PlannerNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/stage.yaml" command="load"/>
    <rosparam file="$(find erfinv_stage)/config/planner.yaml" command="load"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="stage_driver" args="load erfinv_stage/StageDriverNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/stage.yaml" command="load"/>
    <rosparam file="$(find erfinv_stage)/config/mock_stage.yaml" command="load"/>
    <param name="backend" value="mock"/>
    <param name="lock_memory" value="false"/>
    <!-- The shared VM has multi-ms hiccups: never abort a test move on lateness. -->
    <param name="abort_lateness_us" value="0.0"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="coordinator" args="load erfinv_stage/CaptureCoordinatorNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/coordinator.yaml" command="load"/>
    <param name="image_timeout" value="20.0"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="aravis_camera" args="load erfinv_stage/AravisCameraNodelet $(arg manager)">
    <rosparam file="$(find erfinv_stage)/config/aravis_camera.yaml" command="load"/>
    <param name="enable_fake_interface" value="true"/>
    <param name="camera_id" value="$(arg camera_id)"/>
    <param name="width" value="$(arg width)"/>
    <param name="height" value="$(arg height)"/>
    <param name="camera_info_url" value="$(arg camera_info_url)"/>
    <param name="exposure_mode" value=""/>   <!-- the fakes have no ExposureMode -->
    <param name="exposure_time_us" value="1000.0"/>
    <param name="gain" value="0.0"/>
    <param name="trigger_source" value="Software"/>
    <param name="trigger_on_exposure" value="true"/>
    <param name="reconnect_period" value="0.5"/>
    <param name="health_period" value="0.5"/>
  </node>
</launch>
