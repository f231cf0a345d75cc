# Tests of engine/asset (glTF meshes) and engine/image/fs_exr (OpenEXR). Scratch files go to the build dir.
set(FS_ASSET_TEST_DEFS
    FS_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
    FS_ASSET_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    FS_CONTENT_DIR_DEFAULT="${FS_CONTENT_DIR}")

add_executable(test_asset_gltf test_asset_gltf.c)
target_link_libraries(test_asset_gltf PRIVATE fs_asset fs_testlib m)
target_compile_definitions(test_asset_gltf PRIVATE ${FS_ASSET_TEST_DEFS})
add_test(NAME asset_gltf COMMAND test_asset_gltf)
set_tests_properties(asset_gltf PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")

add_executable(test_exr test_exr.c)
target_link_libraries(test_exr PRIVATE fs_image fs_testlib m)
target_compile_definitions(test_exr PRIVATE ${FS_ASSET_TEST_DEFS})
add_test(NAME asset_exr COMMAND test_exr)
set_tests_properties(asset_exr PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")

# TEXCOORD_0 of glTF meshes (textures): component types, missing, bad accessors.
add_executable(test_asset_uv test_asset_uv.c)
target_link_libraries(test_asset_uv PRIVATE fs_asset fs_testlib m)
target_compile_definitions(test_asset_uv PRIVATE ${FS_ASSET_TEST_DEFS})
add_test(NAME asset_uv COMMAND test_asset_uv)
set_tests_properties(asset_uv PROPERTIES ENVIRONMENT "${FS_TEST_ENV}")
