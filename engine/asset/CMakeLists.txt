# fs_asset: content files -> plain C data. glTF meshes through a C++ shim over tinygltf + glm.
add_library(fs_asset STATIC asset_gltf.cpp asset_load.cpp asset_scene.cpp)
fs_public_headers(fs_asset)
target_link_libraries(fs_asset PUBLIC fs_world PRIVATE fs_io TinyGLTF::TinyGLTF glm::glm)
