# fs_asset: content files -> plain C data. glTF meshes through a C++ shim over tinygltf + glm.
add_library(fs_asset STATIC asset_gltf.cpp asset_scene.cpp)
target_include_directories(fs_asset PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_asset PUBLIC fs_world PRIVATE fs_io TinyGLTF::TinyGLTF glm::glm)
