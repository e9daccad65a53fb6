cmake_minimum_required(VERSION 3.16)
project(erfinv_stage)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
add_compile_options(-Wall -Wextra)

# scripts/test --sanitize: AddressSanitizer + UndefinedBehaviorSanitizer, in a build folder of
# its own (build-sanitize/). Any UB report fails the run (no recovery). -O1 (after the build
# type's -O2, so it wins): the usual ASan level, quicker to build, exact stack traces.
option(ERFINV_SANITIZE "build with ASan and UBSan" OFF)
if(ERFINV_SANITIZE)
  add_compile_options(-O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# scripts/fuzz: libFuzzer targets (fuzz/*.cpp) with clang, in build-fuzz/. The libraries get
# coverage instrumentation and ASan + UBSan; nothing else changes.
option(ERFINV_FUZZ "build the libFuzzer targets in fuzz/ (clang)" OFF)
if(ERFINV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ERFINV_FUZZ needs clang (scripts/fuzz configures clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

set(ROS_DEPS
  roscpp nodelet pluginlib std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs
  visualization_msgs diagnostic_msgs diagnostic_updater actionlib actionlib_msgs tf2 tf2_ros
  tf2_geometry_msgs image_transport cv_bridge message_filters dynamic_reconfigure rosbag
  camera_info_manager)

find_package(catkin REQUIRED COMPONENTS ${ROS_DEPS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(Boost REQUIRED COMPONENTS program_options)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# The components link OpenCV's core and imgproc only. imgcodecs (~140 shared libraries, GDAL
# among them: most of a tool's start-up) is in a plugin that core loads when a file is not plain
# TIFF (erfinv_stage_opencv_codecs, below); TIFF goes through libtiff directly.
set(ERFINV_OPENCV_LIBS opencv_core opencv_imgproc)
find_package(TIFF REQUIRED)
find_package(VISP REQUIRED COMPONENTS visp_core visp_tt visp_klt visp_vision visp_io)
find_package(Threads REQUIRED)
find_package(Qt5 REQUIRED COMPONENTS Widgets Charts)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
# GenICam cameras (GigE Vision, USB3 Vision); aravis-0.8.pc also needs libusb-1.0's .pc
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt_cxx)
# LinuxCNC HAL (linuxcnc-uspace-dev): the hal backend is a HAL userspace component.
find_library(LINUXCNC_HAL_LIBRARY linuxcnchal REQUIRED)
find_path(LINUXCNC_INCLUDE_DIR linuxcnc/hal.h REQUIRED)

# ---- messages, services, actions, dynamic_reconfigure (all globbed from their folders) ----
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs nav_msgs actionlib_msgs)

file(GLOB ERFINV_CFGS RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS cfg/*.cfg)
if(ERFINV_CFGS)
  generate_dynamic_reconfigure_options(${ERFINV_CFGS})
endif()

# ---- ROS-free core: one library per component, src/<component>/*.cpp ----
# include/erfinv_stage/<component>/ holds a component's public API; its internal headers live
# beside its sources in src/<component>/. Each component sees only the public headers of the
# components it declares (DEPS): its include root is a folder of links in the build tree holding
# just those, so a wrong-way include (core including timing, say) fails to compile.
#   core <- timing, imaging, deconvolution, motion, camera; experiment <- ros <- nodelets, nodes, tools
#   core, deconvolution <- design (restoration-error model, RTD optimiser, recommendation; NLopt)
#   <- experiment
#   core, timing <- monitor (the Capture Monitor's data) <- monitor_view (its Qt plots), ros
set(ERFINV_COMPONENTS core timing imaging deconvolution motion camera design monitor monitor_view
  experiment ros)
set(ERFINV_ALL_LIBS "")
foreach(c ${ERFINV_COMPONENTS})
  list(APPEND ERFINV_ALL_LIBS erfinv_stage_${c})
endforeach()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${ERFINV_ALL_LIBS} erfinv_stage_nodelets
  CATKIN_DEPENDS ${ROS_DEPS} message_runtime
  DEPENDS OpenCV Boost)

set(ERFINV_INCLUDE_ROOTS ${CMAKE_BINARY_DIR}/component_include)
function(erfinv_component name)
  cmake_parse_arguments(C "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(erfinv_stage_${name} ${srcs})
  set(root ${ERFINV_INCLUDE_ROOTS}/${name})
  file(MAKE_DIRECTORY ${root}/erfinv_stage)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/erfinv_stage/${name} ${root}/erfinv_stage/${name}
       SYMBOLIC)
  target_include_directories(erfinv_stage_${name}
    PUBLIC $<BUILD_INTERFACE:${root}> $<INSTALL_INTERFACE:include>
    PRIVATE ${PROJECT_SOURCE_DIR}/src/${name})
  target_include_directories(erfinv_stage_${name} SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(erfinv_stage_${name} PUBLIC ${C_DEPS})
endfunction()

erfinv_component(core DEPS Eigen3::Eigen Boost::boost ${ERFINV_OPENCV_LIBS} TIFF::TIFF
  ${CMAKE_DL_LIBS})
# OpenCV's imgcodecs behind core's image I/O (src/core/opencv_codecs.hpp): a plugin in core's
# folder, dlopen'ed at the first non-TIFF file.
add_library(erfinv_stage_opencv_codecs MODULE src/core/codecs/opencv_codecs_plugin.cpp)
target_include_directories(erfinv_stage_opencv_codecs PRIVATE ${PROJECT_SOURCE_DIR}/src/core)
target_include_directories(erfinv_stage_opencv_codecs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(erfinv_stage_opencv_codecs PRIVATE opencv_imgcodecs opencv_core)
add_dependencies(erfinv_stage_core erfinv_stage_opencv_codecs)
target_compile_definitions(erfinv_stage_core PRIVATE
  ERFINV_OPENCV_CODECS_PLUGIN="$<TARGET_FILE_NAME:erfinv_stage_opencv_codecs>")
erfinv_component(timing DEPS erfinv_stage_core PkgConfig::GPIOD Threads::Threads ${LINUXCNC_HAL_LIBRARY})
target_include_directories(erfinv_stage_timing PRIVATE ${LINUXCNC_INCLUDE_DIR}/linuxcnc)
erfinv_component(deconvolution DEPS erfinv_stage_core ${ERFINV_OPENCV_LIBS} Threads::Threads)
erfinv_component(imaging DEPS erfinv_stage_core ${ERFINV_OPENCV_LIBS})
# The noise and quantization row loops: vectorised (GCC's -O2 cost model leaves loops with a
# remainder scalar; sqrt needs no errno and a clamp no FP traps to vectorise; neither changes a
# result) and without FMA contraction, so that every target clone gives the same bits.
set(ERFINV_ROW_LOOP_OPTIONS -fno-math-errno -fno-trapping-math -ffp-contract=off)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND ERFINV_ROW_LOOP_OPTIONS -fvect-cost-model=dynamic)
endif()
set_source_files_properties(src/imaging/noise_model.cpp src/imaging/camera_model.cpp
  PROPERTIES COMPILE_OPTIONS "${ERFINV_ROW_LOOP_OPTIONS}")
erfinv_component(motion DEPS erfinv_stage_core ${VISP_LIBRARIES} ${ERFINV_OPENCV_LIBS})
target_include_directories(erfinv_stage_motion SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
# GenICam cameras through Aravis: opening, configuration, stream, stamps (ROS-free).
erfinv_component(camera DEPS erfinv_stage_core PkgConfig::ARAVIS Threads::Threads)
# Choosing a trajectory: NLopt stays out of core (which every component links).
erfinv_component(design DEPS erfinv_stage_core erfinv_stage_deconvolution PkgConfig::NLOPT)
erfinv_component(experiment DEPS erfinv_stage_core erfinv_stage_deconvolution erfinv_stage_imaging
  erfinv_stage_design)
# The Capture Monitor: its data model (ROS-free, Qt-free) and its plots (Qt Charts, no ROS).
erfinv_component(monitor DEPS erfinv_stage_core erfinv_stage_timing)
erfinv_component(monitor_view DEPS erfinv_stage_monitor Qt5::Widgets Qt5::Charts)
# The ROS layer: message conversions, parameters, markers (ROS types, no nodelet).
erfinv_component(ros DEPS erfinv_stage_experiment erfinv_stage_timing erfinv_stage_motion
  erfinv_stage_camera erfinv_stage_monitor ${catkin_LIBRARIES})
target_include_directories(erfinv_stage_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS}
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
add_dependencies(erfinv_stage_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
if(ERFINV_CFGS)
  add_dependencies(erfinv_stage_ros ${PROJECT_NAME}_gencfg)
endif()

# ---- nodelets (the plugin library) and one plain node per nodelet ----
file(GLOB NODELET_SRCS CONFIGURE_DEPENDS src/nodelets/*.cpp)
add_library(erfinv_stage_nodelets ${NODELET_SRCS})
target_link_libraries(erfinv_stage_nodelets erfinv_stage_ros)

# ---- the rviz Capture Monitor panel (rviz_plugins.xml): a plugin library of its own, the only
# target with Qt's moc (AUTOMOC: its Q_OBJECT panel). rviz is found apart from catkin's
# components so that nothing else builds against it.
find_package(rviz REQUIRED)
file(GLOB RVIZ_PANEL_SRCS CONFIGURE_DEPENDS src/rviz/*.cpp)
add_library(erfinv_stage_rviz ${RVIZ_PANEL_SRCS})
set_target_properties(erfinv_stage_rviz PROPERTIES AUTOMOC ON)
target_include_directories(erfinv_stage_rviz SYSTEM PRIVATE ${rviz_INCLUDE_DIRS})
target_link_libraries(erfinv_stage_rviz erfinv_stage_ros erfinv_stage_monitor_view ${rviz_LIBRARIES})

# One executable per source, linked to the libraries given, in devel/lib/erfinv_stage/ (where
# rosrun finds it); the target names go into `list_var`.
function(erfinv_executables list_var sources)
  set(names "")
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} ${ARGN})
    set_target_properties(${name} PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
    list(APPEND names ${name})
  endforeach()
  set(${list_var} ${names} PARENT_SCOPE)
endfunction()

file(GLOB NODE_SRCS CONFIGURE_DEPENDS src/nodes/*.cpp)
erfinv_executables(ERFINV_NODES "${NODE_SRCS}" erfinv_stage_ros)

# ---- tools and benchmarks ----
# tools/*.cpp are ROS-free, but for the ROS clients listed here.
set(ROS_TOOL_SRCS ${PROJECT_SOURCE_DIR}/tools/erfinv_capture.cpp)
file(GLOB TOOL_SRCS CONFIGURE_DEPENDS tools/*.cpp)
list(REMOVE_ITEM TOOL_SRCS ${ROS_TOOL_SRCS})
erfinv_executables(ERFINV_ROS_TOOLS "${ROS_TOOL_SRCS}" erfinv_stage_ros erfinv_stage_monitor_view
  Boost::program_options)
# Each tool links only the components it uses: a one-shot tool's start-up is the libraries it
# loads (erfinv_deblur on TIFF needs neither ViSP nor the drive backends).
erfinv_executables(ERFINV_TOOLS "${TOOL_SRCS}" erfinv_stage_experiment Boost::program_options)
target_link_libraries(erfinv_plan erfinv_stage_timing)
target_link_libraries(erfinv_track erfinv_stage_motion)

# Python tools: copied beside the C++ tools in the devel space (erfinv_experiment runs
# erfinv_figures.py from its own folder) and installed there.
file(GLOB TOOL_SCRIPTS CONFIGURE_DEPENDS tools/*.py)
foreach(s ${TOOL_SCRIPTS})
  get_filename_component(name ${s} NAME)
  configure_file(${s} ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}/${name} COPYONLY)
endforeach()

find_package(benchmark QUIET)
file(GLOB BENCH_SRCS CONFIGURE_DEPENDS bench/*.cpp)
erfinv_executables(ERFINV_BENCHES "${BENCH_SRCS}" erfinv_stage_experiment erfinv_stage_timing
  erfinv_stage_motion Boost::program_options)
foreach(name ${ERFINV_BENCHES})
  # Benchmarks may time internal pieces (the RL engines, say).
  foreach(c ${ERFINV_COMPONENTS})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/${c})
  endforeach()
  target_link_libraries(${name} opencv_imgcodecs)  # scenes and frames read directly
  if(benchmark_FOUND)
    target_link_libraries(${name} benchmark::benchmark)
  endif()
endforeach()

# ---- fuzz targets (ERFINV_FUZZ): fuzz/<name>.cpp, one libFuzzer binary each, in build-fuzz/fuzz/ ----
if(ERFINV_FUZZ)
  # fuzz_ros_*: only the ROS layer's message code (conversions, checked times, bounded
  # deserialisation) over core, timing and monitor, not the whole ROS library with motion,
  # imaging, deconvolution, design and experiment: half the sources to build for CI's smoke run.
  add_library(erfinv_fuzz_ros STATIC src/ros/conversions.cpp src/ros/ros_time.cpp
    src/ros/message_layout.cpp)
  target_link_libraries(erfinv_fuzz_ros PUBLIC erfinv_stage_timing erfinv_stage_monitor
    ${catkin_LIBRARIES})
  target_include_directories(erfinv_fuzz_ros PUBLIC ${ERFINV_INCLUDE_ROOTS}/ros
    ${ERFINV_INCLUDE_ROOTS}/motion)
  target_include_directories(erfinv_fuzz_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS}
    ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  add_dependencies(erfinv_fuzz_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
  file(GLOB FUZZ_SRCS CONFIGURE_DEPENDS fuzz/*.cpp)
  foreach(src ${FUZZ_SRCS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    # The others need only core and timing.
    if(name MATCHES "^fuzz_ros_")
      target_link_libraries(${name} erfinv_fuzz_ros)
    else()
      target_link_libraries(${name} erfinv_stage_timing opencv_imgcodecs)  # seeds: cv::imencode
    endif()
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    foreach(c ${ERFINV_COMPONENTS})
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/${c})
    endforeach()
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    list(APPEND ERFINV_FUZZERS ${name})
  endforeach()
  add_custom_target(fuzzers DEPENDS ${ERFINV_FUZZERS})
endif()

# ---- install: libraries, nodes, tools, benchmarks, plugin XMLs, headers, launch/config/cfg/rviz ----
# (generate_messages and generate_dynamic_reconfigure_options install the message headers and
# Python modules.) test/checks/install_space.sh installs into build/.install and runs a capture
# from there. catkin writes the prefix into setup.sh and the CMake config at configure time, so
# scripts/setup sets it (ERFINV_INSTALL_PREFIX); `cmake --install --prefix` cannot move it.
install(TARGETS ${ERFINV_ALL_LIBS} erfinv_stage_nodelets erfinv_stage_rviz erfinv_stage_opencv_codecs
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS ${ERFINV_NODES} ${ERFINV_TOOLS} ${ERFINV_ROS_TOOLS} ${ERFINV_BENCHES}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS ${TOOL_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config cfg DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(PROGRAMS scripts/erfinv_hal DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES nodelet_plugins.xml rviz_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---- tests ----
# test/unit/<component>/*.cpp: one gtest binary per component, with the shared main.
# test/<name>.test + test/ros/<name>.cpp: a rostest with a gtest node of that name.
# test/<name>.test alone: a rostest of its own nodes. test/checks/*.sh: a plain ctest check.
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(c ${ERFINV_COMPONENTS})
    file(GLOB tsrcs CONFIGURE_DEPENDS test/unit/${c}/*.cpp)
    if(tsrcs)
      catkin_add_gtest(test_${c} test/unit/gtest_main.cpp ${tsrcs}
        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/test)
      target_link_libraries(test_${c} erfinv_stage_${c} opencv_imgcodecs)  # fixtures: imread/imwrite
      target_include_directories(test_${c} PRIVATE ${PROJECT_SOURCE_DIR}/src/${c})
      target_compile_definitions(test_${c} PRIVATE
        ERFINV_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/test/data" ERFINV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    endif()
  endforeach()

  file(GLOB ROSTESTS CONFIGURE_DEPENDS test/*.test)
  # The HAL rostest runs a real halrun session (scripts/erfinv_hal; one per machine, which
  # the RESOURCE_LOCK below keeps to one test at a time). It checks the capture on HAL's own
  # tick record, so non-real-time HAL's late ticks are not errors of the stream: 10 of 10 runs
  # in a row at load 11-15 on a 2-core VM. -DERFINV_HAL_TESTS=OFF leaves it out.
  option(ERFINV_HAL_TESTS "run the tests that start LinuxCNC HAL" ON)
  foreach(t ${ROSTESTS})
    get_filename_component(name ${t} NAME_WE)
    if(name STREQUAL "hal_stage" AND NOT ERFINV_HAL_TESTS)
      continue()
    endif()
    if(EXISTS ${PROJECT_SOURCE_DIR}/test/ros/${name}.cpp)
      add_rostest_gtest(${name}_rostest test/${name}.test test/ros/${name}.cpp
        test/ros/rostest_main.cpp)
      target_link_libraries(${name}_rostest erfinv_stage_ros)
      add_dependencies(${name}_rostest erfinv_stage_nodelets ${ERFINV_NODES})
    else()
      add_rostest(test/${name}.test)
    endif()
  endforeach()
  if(ERFINV_HAL_TESTS)
    set_tests_properties(_ctest_erfinv_stage_rostest_test_hal_stage.test
      _ctest_erfinv_stage_gtest_test_timing PROPERTIES RESOURCE_LOCK linuxcnc_hal)
  endif()

  file(GLOB CHECKS CONFIGURE_DEPENDS test/checks/*.sh)
  foreach(s ${CHECKS})
    get_filename_component(name ${s} NAME_WE)
    add_test(NAME check_${name} COMMAND bash ${s} ${CMAKE_BINARY_DIR})
    set_tests_properties(check_${name} PROPERTIES SKIP_RETURN_CODE 77)  # 77: skipped
  endforeach()
endif()
