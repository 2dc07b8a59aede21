add_library(granular_io STATIC
  scene_file.cpp
  hdf5.cpp
  h5md_writer.cpp
  checkpoint.cpp
  handover.cpp
  atomic_file.cpp
  frame_export.cpp
  particle_file.cpp
)
add_library(granular::io ALIAS granular_io)
target_link_libraries(granular_io PUBLIC granular_core
  PRIVATE tomlplusplus::tomlplusplus hdf5::hdf5 nlohmann_json::nlohmann_json $<BUILD_INTERFACE:granular_warnings>)

granular_pic_twin(granular_io)
