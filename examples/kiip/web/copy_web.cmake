# Copies kiip live's page and three.js's module build into DESTINATION (cmake -P). A missing
# three.js is not an error: the page then says how to install it.
file(MAKE_DIRECTORY "${DESTINATION}")
file(GLOB page "${SOURCE}/*.html" "${SOURCE}/*.js")
file(COPY ${page} DESTINATION "${DESTINATION}")
foreach(name three.module.js three.core.js)
  if(EXISTS "${THREE}/${name}")
    file(COPY "${THREE}/${name}" DESTINATION "${DESTINATION}")
  endif()
endforeach()
