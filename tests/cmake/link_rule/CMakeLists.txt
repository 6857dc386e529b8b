# A small project that checks cmake/LinkRule.cmake itself: a "reader" library
# that reaches a forbidden library through a PRIVATE dependency of a static
# library (a $<LINK_ONLY:...> entry) must fail the configuration; with
# -DBREAK_RULE=OFF the same graph without that edge must pass.
# Run by the ctest build.LinkRuleFailsWhenAReaderLinksTheMesher.
cmake_minimum_required(VERSION 3.20)
project(link_rule_check NONE)
option(BREAK_RULE "Give the reader a path to the forbidden library" ON)
include(${IMPULSE_SOURCE_DIR}/cmake/LinkRule.cmake)

add_library(fake_gmsh INTERFACE)
add_library(fake::gmsh ALIAS fake_gmsh)
add_library(middle INTERFACE)
if(BREAK_RULE)
  target_link_libraries(middle INTERFACE $<LINK_ONLY:fake::gmsh>)
endif()
add_library(reader INTERFACE)
target_link_libraries(reader INTERFACE middle)
impulse_forbid_links(reader FORBIDDEN fake_gmsh)
