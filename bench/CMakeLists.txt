# Benchmarks are not tests: they are built here and run by hand or by `make bench`,
# and their results are recorded in BENCHMARKS.md with the command that produced them.
foreach(dir atmosphere terrain render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
