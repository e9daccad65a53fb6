<!-- The capture planner (erfinv_stage/PlannerNodelet), optionally with rviz.
     roslaunch erfinv_stage planner.launch [rviz:=true] [standalone:=true]
       [manager:=erfinv_manager] [start_manager:=true]
     The planner loads config/stage.yaml and config/planner.yaml into its private namespace
     (/planner/...). In a manager (default) it shares the process with the other nodelets
     of the stack; standalone:=true runs it as the plain node planner_node instead. -->
<launch>
  <arg name="rviz" default="false"/>
  <arg name="standalone" default="false"/>
  <arg name="manager" default="erfinv_manager"/>
  <arg name="start_manager" default="true"/>
  <arg name="stage_config" default="$(find erfinv_stage)/config/stage.yaml"/>
  <arg name="planner_config" default="$(find erfinv_stage)/config/planner.yaml"/>
  <arg name="rviz_config" default="$(find erfinv_stage)/config/erfinv_stage.rviz"/>
  <arg name="rviz_respawn" default="false" doc="restart rviz if it dies (the headless checks)"/>

  <node if="$(eval start_manager and not standalone)" pkg="nodelet" type="nodelet"
        name="$(arg manager)" args="manager" output="screen"/>

  <node unless="$(arg standalone)" pkg="nodelet" type="nodelet" name="planner"
        args="load erfinv_stage/PlannerNodelet $(arg manager)" output="screen" required="true">
    <rosparam file="$(arg stage_config)" command="load"/>
    <rosparam file="$(arg planner_config)" command="load"/>
  </node>

  <node if="$(arg standalone)" pkg="erfinv_stage" type="planner_node" name="planner"
        output="screen" required="true">
    <rosparam file="$(arg stage_config)" command="load"/>
    <rosparam file="$(arg planner_config)" command="load"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"
        respawn="$(arg rviz_respawn)" respawn_delay="1"/>
</launch>
