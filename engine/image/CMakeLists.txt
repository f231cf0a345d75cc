add_library(fs_image STATIC fs_image.c fs_exr.c)
fs_public_headers(fs_image)
target_link_libraries(fs_image PUBLIC fs_base PRIVATE fs_io PkgConfig::STB m OpenEXR::OpenEXRCore)
