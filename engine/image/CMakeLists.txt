add_library(fs_image STATIC fs_image.c fs_exr.c)
target_include_directories(fs_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fs_image PUBLIC fs_base PRIVATE fs_io PkgConfig::STB m OpenEXR::OpenEXRCore)
