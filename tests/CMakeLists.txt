find_package(GTest REQUIRED)
include(GoogleTest)

add_library(facetrack_test_support STATIC support/test_support.cpp support/spawn.cpp)
target_include_directories(facetrack_test_support PUBLIC support)
target_link_libraries(facetrack_test_support PUBLIC GTest::gtest facetrack_csv)
target_compile_definitions(facetrack_test_support PUBLIC
  FACETRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FACETRACK_BIN="$<TARGET_FILE:facetrack>")
add_dependencies(facetrack_test_support facetrack)
target_link_libraries(facetrack_test_support PRIVATE facetrack_warnings)

# DDS tests: test participants, probes and RunContexts.
add_library(facetrack_dds_test_support STATIC support/dds_support.cpp)
target_link_libraries(facetrack_dds_test_support PUBLIC facetrack_test_support facetrack_runtime)
target_link_libraries(facetrack_dds_test_support PRIVATE facetrack_warnings)

# facetrack_test(NAME LABEL sources... LIBS libs...): one gtest binary, every TEST its own ctest
# test with the label.
# SERIAL: real-time tests whose timing claims must not share the CPU with other tests.
# THREADED: the threads of components and DDS listeners meet in it: ThreadSanitizer runs it too
# (scripts/test --sanitizers runs each binary named in <build>/threaded_tests.txt).
file(WRITE "${CMAKE_BINARY_DIR}/threaded_tests.txt" "")
function(facetrack_test name label)
  cmake_parse_arguments(ARG "SERIAL;THREADED" "" "SOURCES;LIBS" ${ARGN})
  if(ARG_THREADED)
    file(APPEND "${CMAKE_BINARY_DIR}/threaded_tests.txt" "${name}\n")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE facetrack_test_support GTest::gtest_main ${ARG_LIBS})
  target_link_libraries(${name} PRIVATE facetrack_warnings)
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  # Names are the test names only (NO_PRETTY_VALUES): stable across discoveries.
  gtest_discover_tests(${name} NO_PRETTY_VALUES PROPERTIES LABELS ${label} RUN_SERIAL ${serial} DISCOVERY_TIMEOUT 60)
endfunction()

facetrack_test(unit_tests unit THREADED
  SOURCES unit/image_model_test.cpp unit/controller_test.cpp unit/quantizer_test.cpp
          unit/driver_test.cpp unit/person_test.cpp unit/config_reader_test.cpp
          unit/runtime_test.cpp unit/protocols_test.cpp unit/deployment_test.cpp unit/convert_test.cpp
          unit/supervisor_test.cpp unit/mcap_test.cpp unit/bridge_test.cpp
  LIBS facetrack_app facetrack_dds_test_support)

# Its own binary: the fakes it registers must not show in other tests' registries.
facetrack_test(registry_test unit
  SOURCES unit/registry_test.cpp
  LIBS facetrack_app facetrack_dds_test_support)

# Its own binary: it replaces operator new to count allocations.
facetrack_test(allocation_test unit
  SOURCES unit/allocation_test.cpp
  LIBS facetrack_tracking_controller_core facetrack_quantizer_core)

facetrack_test(config_errors_test integration
  SOURCES integration/config_errors_test.cpp)

facetrack_test(hostile_input_test integration
  SOURCES integration/hostile_input_test.cpp)

facetrack_test(nodes_test integration THREADED
  SOURCES integration/nodes_test.cpp
  LIBS facetrack_tracking_controller facetrack_quantizer_robust_law facetrack_base_tilt_driver
       facetrack_camera_face_detector facetrack_dds_test_support)

facetrack_test(view_tap_test integration THREADED
  SOURCES integration/view_tap_test.cpp
  LIBS facetrack_dds_test_support)

facetrack_test(system_test integration THREADED
  SOURCES integration/system_test.cpp)

facetrack_test(scenarios_test slow
  SOURCES integration/scenarios_test.cpp)

facetrack_test(hardware_test integration
  SOURCES integration/hardware_test.cpp
  LIBS facetrack::base_tilt_driver_core facetrack::emulators)

facetrack_test(emulated_test slow SERIAL
  SOURCES integration/emulated_test.cpp
  LIBS facetrack_base_tilt_driver facetrack::emulators facetrack_dds_test_support)

facetrack_test(supervisor_test slow SERIAL
  SOURCES integration/supervisor_test.cpp
  LIBS facetrack_app facetrack::emulators facetrack_dds_test_support)

facetrack_test(security_test integration
  SOURCES integration/security_test.cpp
  LIBS facetrack_app facetrack_dds_test_support)

facetrack_test(one_writer_test integration
  SOURCES integration/one_writer_test.cpp
  LIBS facetrack_app facetrack_dds_test_support)

facetrack_test(bridge_test integration SERIAL
  SOURCES integration/bridge_test.cpp)

facetrack_test(bridge_memory_test slow
  SOURCES integration/bridge_memory_test.cpp)

facetrack_test(camera_test integration
  SOURCES integration/camera_test.cpp
  LIBS facetrack::camera_core)

# scripts/soak, shortened: three kills in 45 s (at 10, 20 and 30 s), every one restarted, and the
# run's summary.
add_test(NAME Soak.ShortRunRestartsEveryKill
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/soak 45 10)
set_tests_properties(Soak.ShortRunRestartsEveryKill PROPERTIES
  LABELS slow RUN_SERIAL TRUE
  ENVIRONMENT "FACETRACK_BIN=$<TARGET_FILE:facetrack>"
  PASS_REGULAR_EXPRESSION "kills: 3, restarts: 3\n(.|\n)*launch exit: ok"
  FAIL_REGULAR_EXPRESSION "did not re-converge")

# Outside tools, built from idl/ with other people's code generators only (tests/outside).
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET facetrack_cyclone_types FILES "${PROJECT_SOURCE_DIR}/idl/facetrack.idl")
add_executable(facetrack_cyclone_sub outside/cyclone_sub.c)
target_link_libraries(facetrack_cyclone_sub PRIVATE facetrack_cyclone_types CycloneDDS::ddsc)

facetrack_test(outside_tools_test integration
  SOURCES integration/outside_tools_test.cpp)
target_compile_definitions(outside_tools_test PRIVATE FACETRACK_CYCLONE_SUB="$<TARGET_FILE:facetrack_cyclone_sub>")
add_dependencies(outside_tools_test facetrack_cyclone_sub)

facetrack_test(tools_test integration
  SOURCES integration/tools_test.cpp)

facetrack_test(docs_test unit
  SOURCES integration/docs_test.cpp
  LIBS facetrack_runtime)

# Three hosts in network namespaces (tests/netns/three_hosts.sh; needs root for ip netns). Each
# variant has a domain of its own, and its traffic never leaves its namespaces.
set(netns_domain 229)
foreach(variant "Robot;robot;0" "DiscoveryServer;discovery-server;0" "RobotWithTenPercentLoss;robot;10"
                "RobotSecure;robot-secure;0")
  list(GET variant 0 name)
  list(GET variant 1 kind)
  list(GET variant 2 loss)
  set(work "${CMAKE_CURRENT_BINARY_DIR}/netns/${name}")
  file(MAKE_DIRECTORY "${work}")
  add_test(NAME MultiHost.ThreeHostsConverge${name}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/netns/three_hosts.sh" "$<TARGET_FILE:facetrack>"
            "${PROJECT_SOURCE_DIR}" "${work}" ${netns_domain} ${kind} ${loss})
  set_tests_properties(MultiHost.ThreeHostsConverge${name} PROPERTIES LABELS slow RUN_SERIAL TRUE TIMEOUT 120)
  math(EXPR netns_domain "${netns_domain} + 1")
endforeach()

# The docker image (tests/docker/image_test.sh): built with buildah from a debootstrapped base
# and run here with no engine; the first build takes minutes (later ones reuse .cache/buildah).
add_test(NAME Docker.ImageBuildsAndRunsTheComposedSimulationAsANonRootUser
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/docker/image_test.sh" "${PROJECT_SOURCE_DIR}"
          "${CMAKE_CURRENT_BINARY_DIR}/docker-image" 226 image)
set_tests_properties(Docker.ImageBuildsAndRunsTheComposedSimulationAsANonRootUser PROPERTIES
  LABELS slow RUN_SERIAL TRUE TIMEOUT 1500)
add_test(NAME Docker.ComposeFileIsValidWithOneImageAndARunFolderPerUp
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/docker/image_test.sh" "${PROJECT_SOURCE_DIR}"
          "${CMAKE_CURRENT_BINARY_DIR}/docker-compose" 227 compose)
set_tests_properties(Docker.ComposeFileIsValidWithOneImageAndARunFolderPerUp PROPERTIES LABELS integration)

# SERIAL: a recorder must discover every participant of a lockstep run that lasts 2 s of wall
# time; with another launched run on the same 2 cores, one participant was seen discovered late.
facetrack_test(record_test slow SERIAL
  SOURCES integration/record_test.cpp
  LIBS facetrack_app)
add_subdirectory(fuzz)
