# The dependency rule of the layout (docs/design.md, "Layout"): the file-format
# library impulse::io, and with it every reader of trajectories, datasets and
# weights, links neither Gmsh nor assimp. Checked at configure time over the
# whole transitive link closure (direct, PUBLIC and PRIVATE/LINK_ONLY
# dependencies), so a new dependency that breaks the rule fails the build.

# Every target and library name reachable from `target` through its link
# libraries, into the variable `out`.
function(impulse_link_closure target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo item)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")
    if(item IN_LIST seen OR item MATCHES "^\\$<")
      continue()
    endif()
    list(APPEND seen ${item})
    if(TARGET ${item})
      get_target_property(aliased ${item} ALIASED_TARGET)
      if(aliased)
        list(APPEND todo ${aliased})
        continue()
      endif()
      foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
        get_target_property(deps ${item} ${property})
        if(deps)
          list(APPEND todo ${deps})
        endif()
      endforeach()
    endif()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

# Fails the configuration if `target` links any of the FORBIDDEN names or
# libraries whose path contains one of the FORBIDDEN_PATTERNS.
function(impulse_forbid_links target)
  cmake_parse_arguments(rule "" "" "FORBIDDEN;FORBIDDEN_PATTERNS" ${ARGN})
  impulse_link_closure(${target} closure)
  foreach(item IN LISTS closure)
    set(bad FALSE)
    if(item IN_LIST rule_FORBIDDEN)
      set(bad TRUE)
    endif()
    foreach(pattern IN LISTS rule_FORBIDDEN_PATTERNS)
      if(item MATCHES "${pattern}")
        set(bad TRUE)
      endif()
    endforeach()
    if(bad)
      message(FATAL_ERROR "layout rule broken: ${target} links ${item} (cmake/LinkRule.cmake, docs/design.md)")
    endif()
  endforeach()
endfunction()
