add_library(mpsflow_scene src/mpsflow/scene/Scene.cpp)
target_include_directories(mpsflow_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mpsflow_scene PUBLIC mpsflow_core PRIVATE mpsflow_warnings)
mpsflow_add_test(NAME scene_lattice SOURCES test/test_scene.cpp LIBS mpsflow_scene LABELS unit)
