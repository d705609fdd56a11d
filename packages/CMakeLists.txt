# One folder per component, each with src/ and test/.
add_library(mpsflow_test_support INTERFACE)
target_include_directories(mpsflow_test_support INTERFACE ${CMAKE_SOURCE_DIR}/test/support)

foreach(component core neighbor parallel operators pressure scene io solver)
  add_subdirectory(${component})
endforeach()
