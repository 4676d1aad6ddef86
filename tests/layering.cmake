# The include rules of docs/architecture.md, checked over the source tree (a CTest entry,
# `layering`): each rule names the folders whose files may not include the given prefixes.
#   cmake -DROOT=<repository> -P tests/layering.cmake
set(rules
  "control|server/"                             # control/ never includes server/
  "server/store|server/net/,server/api/,server/teach/,server/app/"
  "server/export|server/net/,server/api/,server/teach/,server/app/"
  "server/api|server/net/,server/app/"           # api/ and teach/: no socket code
  "server/teach|server/net/,server/app/"
  "server/net|server/app/"
)
set(broken "")
set(checked 0)
foreach(rule IN LISTS rules)
  string(REPLACE "|" ";" parts "${rule}")
  list(GET parts 0 folder)
  list(GET parts 1 forbidden)
  string(REPLACE "," ";" forbidden "${forbidden}")
  file(GLOB_RECURSE sources "${ROOT}/${folder}/*.hpp" "${ROOT}/${folder}/*.cpp")
  foreach(source IN LISTS sources)
    math(EXPR checked "${checked} + 1")
    file(STRINGS "${source}" includes REGEX "^[ \t]*#[ \t]*include[ \t]+\"")
    foreach(line IN LISTS includes)
      foreach(prefix IN LISTS forbidden)
        if(line MATCHES "#[ \t]*include[ \t]+\"${prefix}")
          file(RELATIVE_PATH where "${ROOT}" "${source}")
          string(APPEND broken "  ${where}: ${line} (${folder}/ may not include ${prefix})\n")
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()
if(broken)
  message(FATAL_ERROR "include rules broken (docs/architecture.md):\n${broken}")
endif()
message(STATUS "include rules hold in ${checked} files")
