<!-- The stage driver on LinuxCNC HAL (backend hal: hard-timed pulses from a realtime engine).
     Starts HAL with the chosen configuration through scripts/erfinv_hal (it sets RTAPI_UID when
     run as root and runs `halrun -U` on exit), then the driver, which waits for HAL
     (hal/connect_timeout), checks it and sets the drive rules on the stepgen.
       roslaunch erfinv_stage hal_stage.launch                        (sim.hal: no hardware)
       roslaunch erfinv_stage hal_stage.launch hal_config:=mesa_7i96s (Mesa 7i96S over Ethernet)
       roslaunch erfinv_stage hal_stage.launch hal_config:=parport    (parallel port, PREEMPT_RT)
       roslaunch erfinv_stage hal_stage.launch hal_config:=/path/my.hal
     Run LinuxCNC's latency-histogram on the lab PC first (README, lab set-up). -->
<launch>
  <arg name="hal_config" default="sim" doc="sim | mesa_7i96s | parport | a path to a .hal file"/>
  <arg name="hal_file" value="$(eval hal_config if '/' in hal_config else find('erfinv_stage') + '/config/hal/' + hal_config + '.hal')"/>
  <arg name="sim" value="$(eval hal_config == 'sim')"/>
  <arg name="manager" default="" doc="nodelet manager to load the driver into; empty: its own node"/>
  <arg name="stage_config" default="$(find erfinv_stage)/config/stage.yaml"/>
  <arg name="drive_config" default="$(find erfinv_stage)/config/str4_stage.yaml"/>
  <arg name="hal_session" default="$(anon hal_stage)" doc="tags this launch's HAL session: the driver attaches to it only"/>

  <node pkg="erfinv_stage" type="erfinv_hal" name="hal" args="--session=$(arg hal_session) $(arg hal_file)" output="screen"
        required="true"/>

  <node if="$(eval manager == '')" pkg="erfinv_stage" type="stage_driver_node" name="stage_driver"
        output="screen" required="true">
    <rosparam command="load" file="$(arg stage_config)"/>
    <rosparam command="load" file="$(arg drive_config)"/>
    <rosparam command="load" file="$(find erfinv_stage)/config/hal_stage.yaml"/>
    <rosparam if="$(arg sim)" command="load" file="$(find erfinv_stage)/config/hal/sim_drive.yaml"/>
    <param if="$(arg sim)" name="hal/lead_time" value="0.2"/>
    <param if="$(eval hal_config == 'mesa_7i96s')" name="hal/stepgen" value="hm2_7i96s.0.stepgen.00"/>
    <param name="backend" value="hal"/>
    <param name="hal/session" value="$(arg hal_session)"/>
  </node>

  <node unless="$(eval manager == '')" pkg="nodelet" type="nodelet" name="stage_driver"
        args="load erfinv_stage/StageDriverNodelet $(arg manager)" output="screen">
    <rosparam command="load" file="$(arg stage_config)"/>
    <rosparam command="load" file="$(arg drive_config)"/>
    <rosparam command="load" file="$(find erfinv_stage)/config/hal_stage.yaml"/>
    <rosparam if="$(arg sim)" command="load" file="$(find erfinv_stage)/config/hal/sim_drive.yaml"/>
    <param if="$(arg sim)" name="hal/lead_time" value="0.2"/>
    <param if="$(eval hal_config == 'mesa_7i96s')" name="hal/stepgen" value="hm2_7i96s.0.stepgen.00"/>
    <param name="backend" value="hal"/>
    <param name="hal/session" value="$(arg hal_session)"/>
  </node>
</launch>
