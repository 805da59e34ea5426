# The `reflo` command. Every subcommand is one cmd_*.cc file that registers
# itself with REFLO_COMMAND (command.h); flags shared by several subcommands
# are defined once in common_flags.cc.
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
file(GLOB REFLO_CMD_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(reflo main.cc command.cc common_flags.cc subprocess.cc localization_inputs.cc ${REFLO_CMD_SRCS})
target_include_directories(reflo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(reflo PRIVATE gflags glog::glog Threads::Threads)
foreach(m ${REFLO_MODULES})
  if(TARGET reflo_${m})
    target_link_libraries(reflo PRIVATE reflo_${m})
  endif()
endforeach()
