# Fuzzers of every parser of outside input (docs/reliability.md lists them with their figures).
# With clang and FACETRACK_FUZZ=ON each is a libFuzzer binary, run for FACETRACK_FUZZ_SECONDS in
# the slow label (new inputs go to the build tree, never to the repository). Otherwise each replays
# its seed corpus, past findings included, once in the unit label.
set(FACETRACK_FUZZ_SECONDS 30 CACHE STRING "s each fuzzer runs in ctest (FACETRACK_FUZZ=ON)")

function(facetrack_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} facetrack_warnings)
  target_compile_definitions(${name} PRIVATE FACETRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(FACETRACK_FUZZ)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
    file(MAKE_DIRECTORY ${work} ${CMAKE_CURRENT_BINARY_DIR}/findings)
    add_test(NAME ${name}.RunsWithoutAFinding
             COMMAND ${name} -max_total_time=${FACETRACK_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=4096
                     -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/findings/${name}-
                     ${work} ${seeds})
    set_tests_properties(${name}.RunsWithoutAFinding PROPERTIES LABELS "slow;fuzz")
  else()
    target_sources(${name} PRIVATE replay_main.cpp)
    add_test(NAME ${name}.SeedsAndPastFindingsPass COMMAND ${name} ${seeds})
    set_tests_properties(${name}.SeedsAndPastFindingsPass PROPERTIES LABELS unit)
  endif()
endfunction()

facetrack_fuzzer(fuzz_config SOURCES fuzz_config.cpp LIBS facetrack_app)
facetrack_fuzzer(fuzz_mcap SOURCES fuzz_mcap.cpp LIBS facetrack_app)
facetrack_fuzzer(fuzz_create2 SOURCES fuzz_create2.cpp LIBS facetrack::base_tilt_driver_core)
facetrack_fuzzer(fuzz_dynamixel SOURCES fuzz_dynamixel.cpp LIBS facetrack::base_tilt_driver_core)
facetrack_fuzzer(fuzz_face_observation SOURCES fuzz_face_observation.cpp LIBS facetrack_app)
facetrack_fuzzer(fuzz_tracking_command SOURCES fuzz_tracking_command.cpp LIBS facetrack_app)
