<library path="lib/liberfinv_stage_rviz">
  <class name="erfinv_stage/CaptureMonitorPanel" type="erfinv_stage::CaptureMonitorPanel" base_class_type="rviz::Panel">
    <description>Capture Monitor: x(t), v(t), step lateness and the PSFs of the latest capture, with its report's numbers.</description>
  </class>
</library>
