# The lying peer of the ROS 2 fault tests: its own IDL (ROS 2 type names, another layout) in a program of its own,
# since one process cannot hold two layouts under one type name.
find_package(CycloneDDS REQUIRED)  # its imported targets are directory-scoped (ros2/ found it first)
idlc_generate(TARGET artvs_junk_types FILES junk.idl DEFAULT_EXTENSIBILITY final NO_TYPE_INFO)
add_executable(artvs_dds_junk_peer junk_peer.cpp)
set_source_files_properties(junk_peer.cpp PROPERTIES COMPILE_OPTIONS "${ARTVS_WARNINGS}")
target_link_libraries(artvs_dds_junk_peer PRIVATE artvs_junk_types CycloneDDS::ddsc)
set_target_properties(artvs_dds_junk_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
