<!-- The stage driver with its configuration: stage.yaml (travel, limits, frames) + the backend's
     file (mock_stage.yaml or str4_stage.yaml).
       roslaunch erfinv_stage stage_driver.launch                       (mock, own node)
       roslaunch erfinv_stage stage_driver.launch backend:=gpiod        (STR4 on GPIO)
       roslaunch erfinv_stage stage_driver.launch manager:=erfinv_manager   (into a manager) -->
<launch>
  <arg name="backend" default="mock" doc="mock | gpiod"/>
  <arg name="manager" default="" doc="nodelet manager to load into; empty: run as its own node"/>
  <arg name="stage_config" default="$(find erfinv_stage)/config/stage.yaml"/>
  <arg name="driver_config_file" value="$(eval 'mock_stage.yaml' if backend == 'mock' else 'str4_stage.yaml')"/>
  <arg name="driver_config" default="$(find erfinv_stage)/config/$(arg driver_config_file)"/>

  <node if="$(eval manager == '')" pkg="erfinv_stage" type="stage_driver_node" name="stage_driver"
        output="screen" required="true">
    <rosparam command="load" file="$(arg stage_config)"/>
    <rosparam command="load" file="$(arg driver_config)"/>
    <param name="backend" value="$(arg backend)"/>
  </node>

  <node unless="$(eval manager == '')" pkg="nodelet" type="nodelet" name="stage_driver"
        args="load erfinv_stage/StageDriverNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg stage_config)"/>
    <rosparam command="load" file="$(arg driver_config)"/>
    <param name="backend" value="$(arg backend)"/>
  </node>
</launch>
